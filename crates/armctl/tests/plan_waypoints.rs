//! Waypoint plans checked from the outside: sampled densely across the section boundaries
//! (continuity, passage, final state, limits, the velocity integrating to the position),
//! against a brute-force grid over the pass-through velocities built on the single-move planner,
//! against stopping at each waypoint, against a closed form, and on bad input. Property tests
//! over random problems are seeded through PROPTEST_RNG_SEED, as the Makefile does.
#![allow(clippy::needless_range_loop)]

use armctl::plan::{
    plan_any_dof, plan_waypoints, AnyDofProblem, PlanError, PlanErrorKind, PlanOptions,
    Synchronization, Waypoint, WaypointOptions, WaypointProblem, WaypointTrajectory, MAX_WAYPOINTS,
};
use armctl::MAX_DOF;
use proptest::prelude::*;

fn problem(dof: usize, start: &[f64], target: &[f64], vmax: &[f64], amax: &[f64]) -> AnyDofProblem {
    let mut p = AnyDofProblem::new(dof);
    p.position[..dof].copy_from_slice(start);
    p.target_position[..dof].copy_from_slice(target);
    p.max_velocity[..dof].copy_from_slice(vmax);
    p.max_acceleration[..dof].copy_from_slice(amax);
    p
}

fn plan(p: &AnyDofProblem, wps: &[Waypoint]) -> Result<WaypointTrajectory, PlanError> {
    let mut out = WaypointTrajectory::default();
    plan_waypoints(
        &WaypointProblem {
            problem: *p,
            waypoints: wps,
        },
        &WaypointOptions::default(),
        &mut out,
    )?;
    Ok(out)
}

/// One section planned on its own with the single-move planner (the exact policy, illogical
/// calls planned): its duration, +inf where refused.
fn section_time(p: &AnyDofProblem, from: &[f64], v_in: &[f64], to: &[f64], v_out: &[f64]) -> f64 {
    let n = p.dof;
    let mut s = *p;
    s.position[..n].copy_from_slice(&from[..n]);
    s.velocity[..n].copy_from_slice(&v_in[..n]);
    s.target_position[..n].copy_from_slice(&to[..n]);
    s.target_velocity[..n].copy_from_slice(&v_out[..n]);
    let o = PlanOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        ..Default::default()
    };
    plan_any_dof(&s, &o).map_or(f64::INFINITY, |t| t.duration())
}

/// The total time of a chain with the given pass-through velocities (one row per waypoint).
fn chain_time(p: &AnyDofProblem, wps: &[Waypoint], vel: &[[f64; MAX_DOF]]) -> f64 {
    let mut pts = vec![p.position];
    let mut vs = vec![p.velocity];
    for (w, v) in wps.iter().zip(vel) {
        pts.push(w.position);
        vs.push(*v);
    }
    pts.push(p.target_position);
    vs.push(p.target_velocity);
    (0..pts.len() - 1)
        .map(|k| section_time(p, &pts[k], &vs[k], &pts[k + 1], &vs[k + 1]))
        .sum()
}

fn lower(p: &AnyDofProblem, j: usize) -> (f64, f64) {
    (
        p.min_velocity.map_or(-p.max_velocity[j], |m| m[j]),
        p.min_acceleration.map_or(-p.max_acceleration[j], |m| m[j]),
    )
}

/// Checks (a) and (b) by sampling: continuity of position and velocity across every section
/// boundary, each waypoint reached at its boundary time, the final state the target, velocity
/// and acceleration within the (per-direction) limits, the position the integral of the
/// velocity, and the chosen pass-through velocities the sections' own end velocities.
fn check(p: &AnyDofProblem, wps: &[Waypoint], tr: &WaypointTrajectory) -> Result<(), String> {
    let n = p.dof;
    let total = tr.duration();
    if !(total.is_finite() && total >= 0.0) {
        return Err(format!("duration {total}"));
    }
    let scale = |x: f64| 1e-7 * (1.0 + x.abs());
    let starts = tr.section_start_times();
    if starts.len() != wps.len() + 1 || tr.sections().len() != wps.len() + 1 {
        return Err("section count".into());
    }
    // independent of the stored start times: they must be the running sum of the durations
    let mut acc = 0.0;
    for (k, s) in tr.sections().iter().enumerate() {
        if (starts[k] - acc).abs() > 1e-9 * (1.0 + acc) {
            return Err(format!("section {k} starts at {} not {acc}", starts[k]));
        }
        acc += s.duration();
    }
    if (acc - total).abs() > 1e-9 * (1.0 + acc) {
        return Err("total is not the sum of the sections".into());
    }
    // passage and continuity at each waypoint
    for (w, wp) in wps.iter().enumerate() {
        let tb = tr.waypoint_time(w).unwrap();
        let at = tr.at(tb);
        let eps = 1e-7 * (1.0 + tb);
        let (before, after) = (tr.at(tb - eps), tr.at(tb + eps));
        let vel = tr.waypoint_velocity(w).unwrap();
        for j in 0..n {
            let (vmax, amax) = (
                p.max_velocity[j].max(-lower(p, j).0),
                p.max_acceleration[j].max(-lower(p, j).1),
            );
            if (at[j].position - wp.position[j]).abs() > scale(wp.position[j]) {
                return Err(format!(
                    "waypoint {w} joint {j}: at {} not {}",
                    at[j].position, wp.position[j]
                ));
            }
            if (at[j].velocity - vel[j]).abs() > scale(vel[j]) {
                return Err(format!(
                    "waypoint {w} joint {j}: velocity {} not the chosen {}",
                    at[j].velocity, vel[j]
                ));
            }
            let prev = tr.sections()[w].profile(j).unwrap();
            if (prev.final_velocity() - vel[j]).abs() > scale(vel[j])
                || (prev.final_position() - wp.position[j]).abs() > scale(wp.position[j])
            {
                return Err(format!(
                    "waypoint {w} joint {j}: the section before ends elsewhere"
                ));
            }
            if let Some(fixed) = wp.velocity {
                if (vel[j] - fixed[j]).abs() > scale(fixed[j]) {
                    return Err(format!(
                        "waypoint {w} joint {j}: fixed velocity {} not kept ({})",
                        fixed[j], vel[j]
                    ));
                }
            }
            if (before[j].position - after[j].position).abs()
                > 2.0 * eps * vmax * 1.01 + scale(at[j].position)
            {
                return Err(format!(
                    "waypoint {w} joint {j}: position jumps {} -> {}",
                    before[j].position, after[j].position
                ));
            }
            if (before[j].velocity - after[j].velocity).abs()
                > 2.0 * eps * amax * 1.01 + scale(vel[j])
            {
                return Err(format!(
                    "waypoint {w} joint {j}: velocity jumps {} -> {}",
                    before[j].velocity, after[j].velocity
                ));
            }
        }
    }
    // start and final state
    let (s0, sf) = (tr.at(0.0), tr.at(total));
    for j in 0..n {
        if (s0[j].position - p.position[j]).abs() > scale(p.position[j])
            || (s0[j].velocity - p.velocity[j]).abs() > scale(p.velocity[j])
        {
            return Err(format!("joint {j}: start state {:?}", s0[j]));
        }
        if (sf[j].position - p.target_position[j]).abs() > scale(p.target_position[j])
            || (sf[j].velocity - p.target_velocity[j]).abs() > scale(p.target_velocity[j])
        {
            return Err(format!(
                "joint {j}: final state {:?} not ({}, {})",
                sf[j], p.target_position[j], p.target_velocity[j]
            ));
        }
    }
    // limits and integration, densely sampled over the whole movement
    let steps = 4000;
    let dt = total / steps as f64;
    let mut prev = tr.at(0.0);
    let mut integ: Vec<f64> = (0..n).map(|j| prev[j].position).collect();
    let over_start: Vec<bool> = (0..n)
        .map(|j| p.velocity[j] > p.max_velocity[j] || p.velocity[j] < lower(p, j).0)
        .collect();
    for i in 1..=steps {
        let t = dt * i as f64;
        let s = tr.at(t);
        for j in 0..n {
            let (vlo, alo) = lower(p, j);
            let (v, a) = (s[j].velocity, s[j].acceleration);
            if !over_start[j]
                && (v > p.max_velocity[j] * (1.0 + 1e-9) + 1e-12 || v < vlo * (1.0 + 1e-9) - 1e-12)
            {
                return Err(format!(
                    "joint {j}: velocity {v} at {t} outside [{vlo}, {}]",
                    p.max_velocity[j]
                ));
            }
            if a > p.max_acceleration[j] * (1.0 + 1e-9) || a < alo * (1.0 + 1e-9) {
                return Err(format!(
                    "joint {j}: acceleration {a} at {t} outside [{alo}, {}]",
                    p.max_acceleration[j]
                ));
            }
            if !(s[j].position >= p.min_position[j] - 1e-9
                && s[j].position <= p.max_position[j] + 1e-9)
            {
                return Err(format!(
                    "joint {j}: position {} at {t} out of bounds",
                    s[j].position
                ));
            }
            integ[j] += 0.5 * (prev[j].velocity + v) * dt;
        }
        prev = s;
    }
    for j in 0..n {
        // trapezoid rule on a piecewise-quadratic position: error ≤ amax·dt²·T/12 plus a kink per corner
        let amax = p.max_acceleration[j].max(-lower(p, j).1);
        let tol = amax * dt * total + 1e-7 * (1.0 + prev[j].position.abs());
        if (integ[j] - prev[j].position).abs() > tol {
            return Err(format!(
                "joint {j}: integrated velocity ends at {} but the position at {}",
                integ[j], prev[j].position
            ));
        }
    }
    Ok(())
}

/// (e) Rest to rest through the midpoint of a straight line, no velocity limit binding: the best
/// pass-through velocity is the triangle's peak √(a·d) and the total its time 2·√(d/a).
/// Catches a search that never leaves the guesses (stopping gives 2·2·√(d/2/a), 41 % more), a
/// search range that misses the peak, and a total that is not the sum of the sections.
#[test]
fn straight_line_through_the_midpoint_is_one_triangle() {
    for (d, a) in [(2.0, 1.0), (0.3, 7.0), (5.0, 0.4)] {
        let p = problem(1, &[0.0], &[d], &[100.0], &[a]);
        let wps = [Waypoint::new(&[d / 2.0])];
        let tr = plan(&p, &wps).unwrap();
        let want = 2.0 * (d / a).sqrt();
        assert!(
            (tr.duration() - want).abs() < 1e-9 * want,
            "d {d} a {a}: {} not {want}",
            tr.duration()
        );
        let v = tr.waypoint_velocity(0).unwrap()[0];
        assert!((v - (a * d).sqrt()).abs() < 1e-6, "pass-through {v}");
        check(&p, &wps, &tr).unwrap();
    }
    // three waypoints evenly along 0 → 4: the triangle passes them at √2, 2 and √2 rad/s (a = 1)
    // and takes 2·√(4/1) = 4 s; the braking-speed guess gives √2 at the middle, so only the
    // search finds it
    let p = problem(1, &[0.0], &[4.0], &[100.0], &[1.0]);
    let wps = [
        Waypoint::new(&[1.0]),
        Waypoint::new(&[2.0]),
        Waypoint::new(&[3.0]),
    ];
    let tr = plan(&p, &wps).unwrap();
    assert!((tr.duration() - 4.0).abs() < 1e-6, "{}", tr.duration());
    for (w, want) in [2f64.sqrt(), 2.0, 2f64.sqrt()].into_iter().enumerate() {
        assert!(
            (tr.waypoint_velocity(w).unwrap()[0] - want).abs() < 1e-3,
            "waypoint {w}: {:?}",
            tr.waypoint_velocity(w)
        );
    }
    check(&p, &wps, &tr).unwrap();
}

/// (c) Never slower than a brute-force grid over the pass-through velocities (each section planned
/// by the single-move planner): 1–2 joints, 1–2 waypoints. Catches a descent that stops at a
/// poorer local minimum than the grid sees, a search range cut too short, and a chain that
/// plans sections with other end velocities than those it reports.
#[test]
fn never_slower_than_a_grid_search() {
    let cases: Vec<(AnyDofProblem, Vec<Waypoint>)> = vec![
        (
            problem(1, &[0.0], &[1.0], &[1.5], &[2.0]),
            vec![Waypoint::new(&[1.6])],
        ),
        (
            problem(1, &[-1.0], &[2.0], &[0.8], &[1.0]),
            vec![Waypoint::new(&[0.2])],
        ),
        (
            problem(1, &[0.0], &[0.0], &[2.0], &[3.0]),
            vec![Waypoint::new(&[1.0]), Waypoint::new(&[-0.5])],
        ),
        (
            problem(1, &[0.0], &[3.0], &[1.0], &[0.5]),
            vec![Waypoint::new(&[1.0]), Waypoint::new(&[2.5])],
        ),
        (
            problem(2, &[0.0, 0.0], &[2.0, -1.0], &[1.0, 2.0], &[1.0, 3.0]),
            vec![Waypoint::new(&[1.0, 0.5])],
        ),
        (
            problem(2, &[0.0, 1.0], &[1.0, 1.0], &[2.0, 0.7], &[4.0, 1.0]),
            vec![Waypoint::new(&[0.3, 1.8])],
        ),
        (
            problem(2, &[0.0, 0.0], &[3.0, 1.0], &[1.5, 1.0], &[2.0, 0.8]),
            vec![Waypoint::new(&[1.0, 0.5]), Waypoint::new(&[2.0, 0.2])],
        ),
        (
            problem(2, &[0.0, 0.0], &[4.0, 1.0], &[2.0, 3.0], &[1.0, 2.0]),
            vec![Waypoint::new(&[2.0, 0.6])],
        ),
        (
            problem(1, &[0.0], &[6.0], &[1.2], &[1.0]),
            vec![Waypoint::new(&[2.0]), Waypoint::new(&[4.5])],
        ),
        (
            problem(1, &[0.0], &[2.0], &[5.0], &[1.0]),
            vec![Waypoint::new(&[0.4]), Waypoint::new(&[1.1])],
        ),
    ];
    for (mut p, wps) in cases {
        p.velocity[0] = 0.3;
        let tr = plan(&p, &wps).unwrap();
        check(&p, &wps, &tr).unwrap();
        let n = p.dof;
        let vars = n * wps.len();
        let per = match vars {
            1 => 2001,
            2 => 121,
            _ => 17,
        };
        let grid = |j: usize, i: usize| {
            let (lo, hi) = (lower(&p, j).0, p.max_velocity[j]);
            lo + (hi - lo) * i as f64 / (per - 1) as f64
        };
        let mut best = f64::INFINITY;
        let mut idx = vec![0usize; vars];
        loop {
            let mut vel = vec![[0.0; MAX_DOF]; wps.len()];
            for (m, &i) in idx.iter().enumerate() {
                vel[m / n][m % n] = grid(m % n, i);
            }
            best = best.min(chain_time(&p, &wps, &vel));
            let mut m = 0;
            while m < vars {
                idx[m] += 1;
                if idx[m] < per {
                    break;
                }
                idx[m] = 0;
                m += 1;
            }
            if m == vars {
                break;
            }
        }
        // the reported total is what the single-move planner gives for the reported velocities
        let vel: Vec<[f64; MAX_DOF]> = (0..wps.len())
            .map(|w| {
                let mut a = [0.0; MAX_DOF];
                a[..n].copy_from_slice(tr.waypoint_velocity(w).unwrap());
                a
            })
            .collect();
        let again = chain_time(&p, &wps, &vel);
        assert!(
            (again - tr.duration()).abs() < 1e-9 * (1.0 + again),
            "{again} vs {}",
            tr.duration()
        );
        let stop = chain_time(&p, &wps, &vec![[0.0; MAX_DOF]; wps.len()]);
        eprintln!(
            "{} joints, {} waypoints: {} s, grid {best} s, stopping {stop} s",
            n,
            wps.len(),
            tr.duration()
        );
        assert!(
            tr.duration() <= best + 1e-9 * (1.0 + best),
            "{:?}: {} slower than the grid's {best}",
            wps,
            tr.duration()
        );
    }
}

/// (d) Never slower than stopping at every waypoint, and the fixed velocities of a waypoint are
/// kept. Catches a search that accepts a change that lengthens the total, and one that
/// overwrites fixed velocities.
#[test]
fn never_slower_than_stopping_and_keeps_fixed_velocities() {
    let p = problem(
        3,
        &[0.0, 1.0, -1.0],
        &[2.0, -1.0, 0.5],
        &[1.0, 2.0, 0.5],
        &[2.0, 1.0, 3.0],
    );
    let mut wps = vec![
        Waypoint::new(&[0.5, 0.0, 0.0]),
        Waypoint::new(&[1.5, -0.5, 0.3]),
        Waypoint::new(&[1.8, 0.2, 0.4]),
    ];
    let free = plan(&p, &wps).unwrap();
    // deterministic: the same input gives the same plan bit for bit (catches a search seeded
    // from anything but the input)
    assert_eq!(plan(&p, &wps).unwrap(), free);
    assert_eq!(
        plan(&p, &wps).unwrap().duration().to_bits(),
        free.duration().to_bits()
    );
    let stop_time = chain_time(&p, &wps, &[[0.0; MAX_DOF]; 3]);
    assert!(
        free.duration() < stop_time,
        "{} vs stopping {stop_time}",
        free.duration()
    );
    wps[1].velocity = Some([0.0; MAX_DOF]);
    wps[1].velocity.as_mut().unwrap()[..3].copy_from_slice(&[0.4, -0.7, 0.1]);
    let fixed = plan(&p, &wps).unwrap();
    check(&p, &wps, &fixed).unwrap();
    assert!(
        fixed.duration() >= free.duration() - 1e-9,
        "fixing a velocity cannot beat the free optimum here"
    );
    // all fixed at rest: exactly the stop-at-each chain
    for w in wps.iter_mut() {
        w.velocity = Some([0.0; MAX_DOF]);
    }
    let stopped = plan(&p, &wps).unwrap();
    assert!((stopped.duration() - stop_time).abs() < 1e-12 * stop_time);
    // the same input gives the same plan, bit for bit
    assert_eq!(plan(&p, &wps).unwrap(), stopped);
    assert_eq!(
        plan(&p, &wps[..0]).unwrap().duration(),
        section_time(
            &p,
            &p.position,
            &p.velocity,
            &p.target_position,
            &p.target_velocity
        )
    );
}

/// (b) Per-direction limits: the sections keep them and the pass-through velocities stay in
/// [`min_velocity`, `max_velocity`]. Catches a heuristic or search range that reads only the upper limits
/// (it would pass a waypoint beyond `min_velocity`, which the section planner refuses, or
/// search outside the range).
#[test]
fn per_direction_limits_are_kept() {
    let mut p = problem(2, &[3.0, 0.0], &[0.0, 1.0], &[3.0, 2.0], &[2.0, 1.0]);
    let mut vmin = [-1.0; MAX_DOF];
    vmin[1] = -0.5;
    let mut amin = [-0.5; MAX_DOF];
    amin[1] = -3.0;
    p.min_velocity = Some(vmin);
    p.min_acceleration = Some(amin);
    let wps = [Waypoint::new(&[2.0, -0.5]), Waypoint::new(&[1.0, 0.5])];
    let tr = plan(&p, &wps).unwrap();
    check(&p, &wps, &tr).unwrap();
    for w in 0..2 {
        assert!(tr.waypoint_velocity(w).unwrap()[0] >= -1.0 - 1e-12);
    }
    assert!(tr.duration() < chain_time(&p, &wps, &[[0.0; MAX_DOF]; 2]));
}

/// (f) Bad input: each refusal is typed and names the joint, the waypoint and the bound; nothing
/// panics. Catches a check that names the wrong index, misses NaN (NaN compares false) or
/// lets a waypoint beyond the bounds reach the search.
#[test]
fn bad_input_is_refused_with_the_waypoint_and_joint() {
    let mut p = problem(2, &[0.0, 0.0], &[1.0, 1.0], &[1.0, 1.0], &[1.0, 1.0]);
    p.min_position[1] = -2.0;
    p.max_position[1] = 2.0;
    let ok = Waypoint::new(&[0.5, 0.5]);
    let mut bad = ok;
    bad.position[1] = 2.5;
    match plan(&p, &[ok, bad]) {
        Err(
            e @ PlanError::WaypointOutOfRange {
                joint: 1,
                waypoint: 1,
                quantity: "position",
                value,
                bound,
            },
        ) => {
            assert_eq!((value, bound), (2.5, 2.0));
            assert_eq!(e.kind(), PlanErrorKind::OutOfReach);
            assert_eq!((e.joint(), e.waypoint()), (Some(1), Some(1)));
            assert!(e.to_string().contains("waypoint 1"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let mut nan = ok;
    nan.position[0] = f64::NAN;
    assert!(matches!(
        plan(&p, &[nan]),
        Err(PlanError::WaypointNotFinite {
            joint: 0,
            waypoint: 0,
            quantity: "position",
            ..
        })
    ));
    let mut fast = ok;
    fast.velocity = Some([0.0; MAX_DOF]);
    fast.velocity.as_mut().unwrap()[1] = -1.5;
    assert!(matches!(
        plan(&p, &[ok, ok, fast]),
        Err(PlanError::WaypointOutOfRange { joint: 1, waypoint: 2, quantity: "velocity", value, bound }) if value == -1.5 && bound == -1.0
    ));
    let mut inf = ok;
    inf.velocity = Some([f64::INFINITY; MAX_DOF]);
    assert!(matches!(
        plan(&p, &[inf]),
        Err(PlanError::WaypointNotFinite {
            joint: 0,
            waypoint: 0,
            quantity: "velocity",
            ..
        })
    ));
    let many = vec![ok; MAX_WAYPOINTS + 1];
    assert!(
        matches!(plan(&p, &many), Err(PlanError::TooManyWaypoints { got, max, .. }) if got == MAX_WAYPOINTS + 1 && max == MAX_WAYPOINTS)
    );
    assert!(
        plan(&p, &many[..MAX_WAYPOINTS]).is_ok(),
        "the stated maximum is taken"
    );
    assert!(matches!(
        Waypoint::from_slices(3, 2, &[0.0, 1.0, 2.0], None),
        Err(PlanError::WaypointLength {
            joint: 2,
            waypoint: 3,
            quantity: "position",
            got: 3,
            expected: 2
        })
    ));
    assert!(matches!(
        Waypoint::from_slices(0, 2, &[0.0, 1.0], Some(&[0.0])),
        Err(PlanError::WaypointLength {
            joint: 1,
            waypoint: 0,
            quantity: "velocity",
            got: 1,
            expected: 2
        })
    ));
    // a bad limit is the section planner's refusal
    p.max_acceleration[0] = f64::NAN;
    assert!(matches!(
        plan(&p, &[ok]),
        Err(PlanError::NotFinite { joint: 0, .. })
    ));
    p.max_acceleration[0] = 1.0;
    p.dof = 0;
    assert!(matches!(plan(&p, &[ok]), Err(PlanError::NoJoints { .. })));
}

/// Sampling outside the movement: before 0 the start state, after the end the final velocity
/// continued, a NaN time the start. Catches a section lookup that indexes past the last
/// section or reads NaN as the end.
#[test]
fn sampling_outside_the_movement() {
    let mut p = problem(1, &[0.0], &[1.0], &[1.0], &[1.0]);
    p.target_velocity[0] = 0.5;
    let tr = plan(&p, &[Waypoint::new(&[0.4])]).unwrap();
    assert_eq!(tr.at(-1.0)[0].position, 0.0);
    assert_eq!(tr.at(f64::NAN)[0].position, 0.0);
    let late = tr.at(tr.duration() + 2.0)[0];
    assert!(
        (late.position - 2.0).abs() < 1e-9 && late.velocity == 0.5 && late.acceleration == 0.0,
        "{late:?}"
    );
    assert_eq!(tr.section_at(tr.duration() + 1.0), 1);
    assert_eq!(tr.section_at(f64::INFINITY), 1);
}

fn random_problem() -> impl Strategy<Value = (AnyDofProblem, Vec<Waypoint>)> {
    (
        1usize..=6,
        1usize..=4,
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(-1.0f64..1.0, 200),
    )
        .prop_map(|(n, k, directional, fix, r)| {
            // Ruckig's distribution, roughly: positions N(0, 4) (here uniform ±8), limits U(0.1, 12)
            let mut it = r.into_iter();
            let mut u = move || it.next().unwrap();
            let mut p = AnyDofProblem::new(n);
            for j in 0..n {
                p.position[j] = 8.0 * u();
                p.target_position[j] = 8.0 * u();
                p.velocity[j] = 0.8 * u();
                p.target_velocity[j] = 0.5 * u();
                p.max_velocity[j] = 6.05 + 5.95 * u() + p.target_velocity[j].abs();
                p.max_acceleration[j] = 6.05 + 5.95 * u();
            }
            if directional {
                let mut vmin = [0.0; MAX_DOF];
                let mut amin = [0.0; MAX_DOF];
                for j in 0..n {
                    vmin[j] = -(6.05 + 5.95 * u()) - p.target_velocity[j].abs();
                    amin[j] = -(6.05 + 5.95 * u());
                }
                p.min_velocity = Some(vmin);
                p.min_acceleration = Some(amin);
            }
            let wps = (0..k)
                .map(|w| {
                    let mut wp = Waypoint::new(&[0.0; MAX_DOF]);
                    for j in 0..n {
                        wp.position[j] = 8.0 * u();
                    }
                    if fix && w == 0 {
                        let mut v = [0.0; MAX_DOF];
                        for j in 0..n {
                            // within both velocity limits (the lower one is at most −0.1 − |vf|)
                            v[j] = 0.09 * u();
                        }
                        wp.velocity = Some(v);
                    }
                    wp
                })
                .collect();
            (p, wps)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    /// Random waypoint problems: no panic, every plan passes (a) and (b), and is never slower
    /// than stopping at every free waypoint.
    #[test]
    fn random_waypoint_problems((p, wps) in random_problem()) {
        match plan(&p, &wps) {
            Ok(tr) => {
                check(&p, &wps, &tr).map_err(|e| TestCaseError::fail(format!("{e}: {p:?} {wps:?}")))?;
                let stop: Vec<[f64; MAX_DOF]> = wps.iter().map(|w| w.velocity.unwrap_or([0.0; MAX_DOF])).collect();
                let t_stop = chain_time(&p, &wps, &stop);
                prop_assert!(tr.duration() <= t_stop * (1.0 + 1e-12), "{} vs stopping {}", tr.duration(), t_stop);
            }
            Err(PlanError::PrecisionLoss { .. }) => {}
            Err(e) => prop_assert!(false, "refused: {e:?} {p:?} {wps:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]
    /// Random waypoint problems inside tight position bounds (0.2 rad beyond the points): many
    /// pass-through velocities make a section leave the bounds, so the search meets refusals.
    /// No panic; a plan passes (a) and (b) (its positions within the bounds included); a refusal
    /// is one the start's forced overshoot or the target's run-up explains (out of reach).
    /// Catches a search that keeps a refused evaluation or lets a section out of the bounds.
    #[test]
    fn random_waypoint_problems_in_bounds((mut p, wps) in random_problem()) {
        for j in 0..p.dof {
            let pts = wps.iter().map(|w| w.position[j]).chain([p.position[j], p.target_position[j]]);
            let (lo, hi) = pts.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
            p.min_position[j] = lo - 0.2;
            p.max_position[j] = hi + 0.2;
        }
        match plan(&p, &wps) {
            Ok(tr) => check(&p, &wps, &tr).map_err(|e| TestCaseError::fail(format!("{e}: {p:?} {wps:?}")))?,
            Err(PlanError::PrecisionLoss { .. }) => {}
            Err(e) => prop_assert_eq!(e.kind(), PlanErrorKind::OutOfReach, "{:?}", e),
        }
    }
}
