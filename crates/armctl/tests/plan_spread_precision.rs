//! Legal problems once refused as a precision loss, most in the spread shape (issue 15's
//! regression), the rest found by the fuzz runs that checked the fix: each is planned in both
//! policies, both shapes, with and without the overspeed band, and the plan checked
//! independently (integrated from its start, within its limits).
#![allow(clippy::needless_range_loop)]

use armctl_support::plan_check;

use armctl::plan::{plan, PlanOptions, Problem, Shape, Synchronization};
use armctl_support::ruckig_distribution;

use plan_check::check_trajectory;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use ruckig_distribution::ruckig_problem;

/// Both policies, both shapes, the overspeed band on and off.
fn all_options() -> impl Iterator<Item = PlanOptions> {
    [Synchronization::Paper, Synchronization::Exact]
        .into_iter()
        .flat_map(|s| {
            [Shape::Spread, Shape::Trapezoid]
                .into_iter()
                .flat_map(move |shape| {
                    [false, true]
                        .into_iter()
                        .map(move |forbid_overspeed| PlanOptions {
                            synchronization: s,
                            shape,
                            reject_illogical: false,
                            forbid_overspeed,
                            ..Default::default()
                        })
                })
        })
}

fn case_a() -> Problem<6> {
    Problem {
        position: [
            -0.028720720108617925,
            -1.8210979066121666,
            3.440330990039776,
            2.390116757729446,
            1.856732382217361,
            -3.1876313989480276,
        ],
        velocity: [
            -3.794711652776482e-14,
            3.173234448783152,
            0.0,
            0.0,
            0.010145365697125411,
            0.0,
        ],
        target_position: [
            -0.03365906554419151,
            -4.357326759112933,
            3.7419170899454013,
            -1.6297659043056276,
            4.874062386306971,
            0.8161693779713142,
        ],
        target_velocity: [
            0.0,
            -2.122578010936521,
            0.0,
            -1.6683554664957891,
            0.002774997052759393,
            0.0,
        ],
        max_velocity: [
            18.457632413504196,
            2.9350120577482355,
            0.017217231078953624,
            1.9668608220729968,
            0.010145365697125411,
            15.127596492876528,
        ],
        max_acceleration: [
            4.298937228192902,
            0.9117870442172855,
            0.5555909940458832,
            0.10510148421556087,
            24.98708939800391,
            0.1161731842127814,
        ],
        min_position: [f64::NEG_INFINITY; 6],
        max_position: [f64::INFINITY; 6],
        min_velocity: None,
        min_acceleration: None,
    }
}

fn case_b() -> Problem<6> {
    Problem {
        position: [
            1.7467094824657234,
            -0.9394624723141396,
            0.23665301569213515,
            2.6300442407390463,
            1.1349787783040632,
            1.2344488131539393,
        ],
        velocity: [
            -2.240452904222076e-14,
            0.0,
            0.0,
            0.0445525782105129,
            -9.863058334279212e-14,
            0.007395864251264328,
        ],
        target_position: [
            1.7467061864056277,
            -0.32025260035645875,
            -0.49097844124546697,
            -4.0624407485518645,
            -0.45761080764578566,
            1.234448962046323,
        ],
        target_velocity: [
            0.0,
            0.04395182862255614,
            0.0,
            0.0,
            -0.12994989081461647,
            0.007395864251264328,
        ],
        max_velocity: [
            0.013291620697910862,
            0.14511617307908944,
            82.53815977932423,
            0.0445525782105129,
            0.7653263402670374,
            0.01006288653902036,
        ],
        max_acceleration: [
            4.55586682101257,
            0.01136205054627351,
            0.8822156358600941,
            36.334037946584296,
            4.77059941067792,
            90.93957693338996,
        ],
        min_position: [f64::NEG_INFINITY; 6],
        max_position: [f64::INFINITY; 6],
        min_velocity: None,
        min_acceleration: None,
    }
}

#[test]
fn the_issues_two_problems_plan_in_every_shape() {
    for (name, pr) in [("a", case_a()), ("b", case_b())] {
        for o in all_options() {
            let tr = plan(&pr, &o).unwrap_or_else(|e| panic!("{name} {o:?}: {e}"));
            check_trajectory(&tr, &pr).unwrap_or_else(|e| panic!("{name} {o:?}: {e}"));
        }
    }
}

/// Found by the 10⁷-input fuzz run after the fix above: a joint at rest asked to move 1e-100 rad
/// beside joints that take 2.1 s, the overspeed band on (so its speed of travel is capped at 0).
/// The spread in reverse accepted standing still — the miss of 1e-100 rad judged against the
/// limit's reach (0.075 rad/s × 2.1 s) rather than the joint's own motion — and the plan was
/// refused as a precision loss at the end. Catches a landing check scaled by the limits.
#[test]
fn a_distance_far_below_the_limits_reach_is_planned() {
    let pr = Problem::<5> {
        position: [
            -0.12272831311512933,
            -2.3199359121080336,
            5e-324,
            2.209246967269398,
            -1.6778667887388419,
        ],
        velocity: [
            0.7522250890416133,
            0.0,
            0.0,
            1.3109145306272845,
            -0.01724530950638948,
        ],
        target_position: [
            1.6189059281300073,
            2.9176012817578396,
            1e-100,
            2.209246967269398,
            -1.6778667887388419,
        ],
        target_velocity: [0.0, 0.0, 0.0, 0.0, -0.019487968297971274],
        max_velocity: [
            1.014117669537266,
            2.67334030304637,
            0.07478386193333156,
            1.3745813375551055,
            0.0268482415524301,
        ],
        max_acceleration: [
            1.2592129564724603,
            14.461712714468804,
            0.18921312018404057,
            3.904055507752815,
            21.221298485325367,
        ],
        min_position: [f64::NEG_INFINITY; 5],
        max_position: [f64::INFINITY; 5],
        min_velocity: None,
        min_acceleration: None,
    };
    for o in all_options() {
        let tr = plan(&pr, &o).unwrap_or_else(|e| panic!("{o:?}: {e}"));
        check_trajectory(&tr, &pr).unwrap_or_else(|e| panic!("{o:?}: {e}"));
    }
}

/// Found by two 10⁸-input fuzz runs: a joint with nothing to move asked to end at a final
/// velocity of rounding size (1e-199 rad/s beside a joint that takes 4.4 s; -8.2e-77 rad/s
/// among six). The ramp to it lasts 1e-200 s and is dropped at the end as below the time
/// resolution, and the plan's end velocity was held to a margin reckoned without that ramp's
/// slope (1e-208 rad/s): refused. Catches a landing check that forgets a dropped piece.
#[test]
fn a_final_velocity_of_rounding_size_is_planned() {
    let two = Problem::<2> {
        position: [-2.9027695124742503, 1.2060883497367811],
        velocity: [-0.09766024800970995, 0.0],
        target_position: [1.2407873655298696, 1.2060883497367811],
        target_velocity: [0.0, 1.036186953089117e-199],
        max_velocity: [0.15611832375465517, 0.6298498770327372],
        max_acceleration: [24.04038849626444, 2.2794184724200246],
        min_position: [f64::NEG_INFINITY; 2],
        max_position: [f64::INFINITY; 2],
        min_velocity: None,
        min_acceleration: None,
    };
    let six = Problem::<6> {
        position: [
            2.8261387045090407,
            -2.708216983291371,
            0.16356145571068925,
            -0.1852597848477915,
            2.0460059510185395,
            1.8680247196154731,
        ],
        velocity: [
            -0.20344721823322243,
            0.0,
            5.441637070268391,
            0.5380104465265692,
            0.015498027385127679,
            -0.00123555488682296,
        ],
        target_position: [
            0.32753490501258886,
            -2.708216983291371,
            0.6512703135728994,
            -2.300068665598535,
            -1.4914625772487984,
            -0.6747997253376057,
        ],
        target_velocity: [
            -0.0,
            -8.158815332371258e-77,
            -0.0,
            -0.0,
            0.0074233760167544665,
            -0.005088653861043838,
        ],
        max_velocity: [
            0.5760751389932007,
            0.025316447389958897,
            7.4234107985919735,
            0.7847991535813527,
            0.025405553671627962,
            0.005370214186758369,
        ],
        max_acceleration: [
            0.0010211254913145553,
            4.312958813717325,
            0.03331944778446971,
            0.010585700818991912,
            0.00361174641452691,
            0.45320065803640663,
        ],
        min_position: [f64::NEG_INFINITY; 6],
        max_position: [f64::INFINITY; 6],
        min_velocity: None,
        min_acceleration: None,
    };
    for o in all_options() {
        let tr = plan(&two, &o).unwrap_or_else(|e| panic!("two {o:?}: {e}"));
        check_trajectory(&tr, &two).unwrap_or_else(|e| panic!("two {o:?}: {e}"));
        let tr = plan(&six, &o).unwrap_or_else(|e| panic!("six {o:?}: {e}"));
        check_trajectory(&tr, &six).unwrap_or_else(|e| panic!("six {o:?}: {e}"));
    }
}

/// Ruckig's distribution with the edges its own tests probe pushed in: start and final speeds
/// of rounding size (±1e-16…1e-10 rad/s) of either sign, a velocity limit equal to the start
/// speed, a start just above the limit (a brake), no displacement, a displacement of rounding
/// size or far below it (1e-300…1e-20 rad), a final speed far below rounding (1e-300…1e-20
/// rad/s). Every call is legal (reject_illogical off), so every one must be planned.
fn edge_problem<const N: usize>(rng: &mut StdRng) -> Problem<N> {
    let mut p: Problem<N> = ruckig_problem(rng);
    let tiny = |rng: &mut StdRng| {
        let m = 10f64.powf(rng.random_range(-16.0..-10.0));
        if rng.random_bool(0.5) {
            m
        } else {
            -m
        }
    };
    for i in 0..N {
        match rng.random_range(0..10) {
            0 => p.velocity[i] = tiny(rng),
            1 => p.target_velocity[i] = tiny(rng) * p.target_velocity[i].signum().max(0.0),
            7 => {
                p.target_velocity[i] = 10f64.powf(rng.random_range(-300.0..-20.0))
                    * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
            }
            2 => {
                p.max_velocity[i] = p.velocity[i]
                    .abs()
                    .max(p.target_velocity[i].abs())
                    .max(1e-3)
            }
            3 => {
                p.velocity[i] = p.max_velocity[i]
                    * (1.0 + 0.5 * rng.random::<f64>())
                    * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
            }
            4 => p.target_position[i] = p.position[i],
            5 => p.target_position[i] = p.position[i] + tiny(rng),
            6 => {
                p.target_position[i] = p.position[i]
                    + 10f64.powf(rng.random_range(-300.0..-20.0))
                        * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
            }
            _ => {}
        }
    }
    p
}

#[test]
fn edge_problems_plan_in_every_shape() {
    let mut rng = StdRng::seed_from_u64(15);
    let mut failures = Vec::new();
    let count = std::env::var("EDGE_COUNT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if cfg!(debug_assertions) {
            4_000
        } else {
            40_000
        });
    for k in 0..count {
        let pr: Problem<6> = edge_problem(&mut rng);
        for o in all_options() {
            let r = plan(&pr, &o)
                .map_err(|e| e.to_string())
                .and_then(|tr| check_trajectory(&tr, &pr));
            if let Err(e) = r {
                failures.push(format!(
                    "{k} {:?}/{:?}: {e}\n  {pr:?}",
                    o.synchronization, o.shape
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} plans failed; first: {}",
        failures.len(),
        all_options().count() * count,
        failures[..failures.len().min(5)].join("\n")
    );
}
