//! A fingerprint of every output bit of the planner over a fixed problem set, shared by the
//! stored-fingerprint test (`plan_fingerprint.rs`) and the `plan_count` example. A change meant to leave plans alone must leave it unchanged.
#![allow(dead_code)]

use armctl::plan::{plan, PlanOptions, Problem, Synchronization};
use rand::rngs::StdRng;
use rand::SeedableRng;

use crate::ruckig_distribution::ruckig_problem;

/// A fingerprint of every output bit of `plan` over the distribution, perturbed towards the
/// edges (start speeds above the limit, zero displacements, bounded ranges), for both policies
/// and shapes: a change meant to leave behaviour alone must leave it unchanged.
pub fn fingerprint<const N: usize>(count: usize) -> u64 {
    use armctl::plan::Shape;
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x100000001b3);
        }
    };
    let mut rng = StdRng::seed_from_u64(42);
    let base: Vec<Problem<N>> = (0..count).map(|_| ruckig_problem(&mut rng)).collect();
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
                for (reject_illogical, forbid_overspeed) in
                    [(false, false), (true, false), (false, true)]
                {
                    let o = PlanOptions {
                        synchronization: sync,
                        shape,
                        reject_illogical,
                        forbid_overspeed,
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
                                    | u64::from(t.daring_joints()[i]) << 1
                                    | u64::from(t.overspeed_joints()[i]) << 2);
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

/// The fingerprints for 1, 3, 6 and 7 joints over `count` problems each.
pub fn fingerprints(count: usize) -> [u64; 4] {
    [
        fingerprint::<1>(count),
        fingerprint::<3>(count),
        fingerprint::<6>(count),
        fingerprint::<7>(count),
    ]
}
