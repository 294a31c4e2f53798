//! Plans Ruckig's benchmark distribution (the one of benches/plan.rs) in a loop, for counting
//! instructions per call under `valgrind --tool=callgrind`, which is repeatable where wall-clock
//! time is not. Usage: `plan_count <joints: 1|3|6|7> <exact|paper|exact_into> <calls>`; run it
//! with 0 calls too and subtract, which leaves the planning alone.

use armctl::plan::{plan, plan_into, PlanOptions, Problem, Synchronization, Trajectory};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::hint::black_box;

#[path = "../tests/support/ruckig_distribution.rs"]
mod ruckig_distribution;
use ruckig_distribution::ruckig_problem;

fn problems<const N: usize>(count: usize) -> Vec<Problem<N>> {
    let mut rng = StdRng::seed_from_u64(42);
    (0..count).map(|_| ruckig_problem(&mut rng)).collect()
}

fn run<const N: usize>(mode: &str, calls: usize) {
    let probs = problems::<N>(4096);
    let o = PlanOptions {
        synchronization: if mode == "paper" {
            Synchronization::Paper
        } else {
            Synchronization::Exact
        },
        reject_illogical: false,
        ..Default::default()
    };
    let mut out = Trajectory::<N>::default();
    for k in 0..calls {
        let p = black_box(&probs[k & 4095]);
        if mode == "exact_into" {
            black_box(plan_into(p, &o, &mut out)).ok();
        } else {
            black_box(plan(p, &o)).ok();
        }
    }
}

/// A fingerprint of every output bit of `plan` over the distribution, perturbed towards the
/// edges (start speeds above the limit, zero displacements, bounded ranges), for both policies
/// and shapes: a change meant to leave behaviour alone must leave it unchanged.
fn fingerprint<const N: usize>(count: usize) -> u64 {
    use armctl::plan::Shape;
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x100000001b3);
        }
    };
    let base = problems::<N>(count);
    for (k, p0) in base.iter().enumerate() {
        let mut p = *p0;
        for i in 0..N {
            match (k + i) % 7 {
                1 => p.velocity[i] *= 8.0,
                2 => p.target_position[i] = p.position[i],
                3 => p.target_velocity[i] = 0.0,
                4 => {
                    p.min_position[i] = p.position[i].min(p.target_position[i]) - 0.5;
                    p.max_position[i] = p.position[i].max(p.target_position[i]) + 0.5;
                }
                5 => p.velocity[i] = 0.0,
                _ => {}
            }
        }
        for sync in [Synchronization::Exact, Synchronization::Paper] {
            for shape in [Shape::Spread, Shape::Trapezoid] {
                for reject_illogical in [false, true] {
                    let o = PlanOptions {
                        synchronization: sync,
                        shape,
                        reject_illogical,
                        ..Default::default()
                    };
                    match plan(&p, &o) {
                        Ok(t) => {
                            eat(t.duration().to_bits());
                            eat(u64::from(t.extended()));
                            for i in 0..N {
                                let pr = t.profile(i);
                                eat(pr.duration().to_bits());
                                eat(pr.final_position().to_bits());
                                eat(pr.final_velocity().to_bits());
                                for s in pr.segments() {
                                    eat(s.start_time.to_bits());
                                    eat(s.position.to_bits());
                                    eat(s.velocity.to_bits());
                                    eat(s.acceleration.to_bits());
                                }
                                let st = pr.at(-1.0);
                                eat(st.position.to_bits()
                                    ^ st.velocity.to_bits().rotate_left(1)
                                    ^ st.acceleration.to_bits().rotate_left(2));
                                eat(t.min_durations()[i].to_bits());
                                match t.blocked_intervals()[i] {
                                    Some((lo, hi)) => {
                                        eat(lo.to_bits());
                                        eat(hi.to_bits());
                                    }
                                    None => eat(7),
                                }
                                eat(u64::from(t.relaxed()[i])
                                    | u64::from(t.daring_joints()[i]) << 1);
                            }
                        }
                        Err(e) => {
                            for b in format!("{e:?}").bytes() {
                                eat(u64::from(b));
                            }
                        }
                    }
                }
            }
        }
    }
    h
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(6);
    let mode = args.get(2).map_or("exact", String::as_str);
    let calls: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(4096);
    if mode == "fingerprint" {
        let f = [
            fingerprint::<1>(calls),
            fingerprint::<3>(calls),
            fingerprint::<6>(calls),
            fingerprint::<7>(calls),
        ];
        println!("{f:016x?}");
        return;
    }
    match n {
        1 => run::<1>(mode, calls),
        3 => run::<3>(mode, calls),
        7 => run::<7>(mode, calls),
        _ => run::<6>(mode, calls),
    }
}
