//! Ruckig's random planning problems, shared by the plan tests, the plan benchmark and the
//! `plan_count` example, so that each draws exactly the same problems.

use armctl::plan::Problem;
use rand::rngs::StdRng;
use rand::RngExt;
use rand_distr::{Distribution, Normal, Uniform};

/// Ruckig's benchmark distribution (test/randomizer.hpp): positions ~ N(0, 4); velocities from
/// N(0, 0.8) with probability 0.9 (start) / 0.7 (target), else 0; vmax = U(0.1, 12) + |vf|;
/// amax = U(0.1, 12).
pub fn ruckig_problem<const N: usize>(rng: &mut StdRng) -> Problem<N> {
    let pos = Normal::new(0.0, 4.0).unwrap();
    let vel = Normal::new(0.0, 0.8).unwrap();
    let lim = Uniform::new(0.1, 12.0).unwrap();
    let mut p = Problem::<N>::rest_to_rest([0.0; N], [0.0; N], [1.0; N], [1.0; N]);
    for i in 0..N {
        p.position[i] = pos.sample(rng);
        p.target_position[i] = pos.sample(rng);
        p.velocity[i] = if rng.random_bool(0.9) {
            vel.sample(rng)
        } else {
            0.0
        };
        p.target_velocity[i] = if rng.random_bool(0.7) {
            vel.sample(rng)
        } else {
            0.0
        };
        p.max_velocity[i] = lim.sample(rng) + p.target_velocity[i].abs();
        p.max_acceleration[i] = lim.sample(rng);
    }
    p
}

/// The per-direction variant of [`ruckig_problem`]: the same draws, then for each joint a lower
/// velocity limit −(U(0.1, 12) + |vf|) and a lower acceleration limit −U(0.1, 12), drawn
/// independently of the upper ones.
#[allow(dead_code)]
pub fn ruckig_problem_per_direction<const N: usize>(rng: &mut StdRng) -> Problem<N> {
    let mut p = ruckig_problem::<N>(rng);
    let lim = Uniform::new(0.1, 12.0).unwrap();
    let mut vmin = [0.0; N];
    let mut amin = [0.0; N];
    for i in 0..N {
        vmin[i] = -(lim.sample(rng) + p.target_velocity[i].abs());
        amin[i] = -lim.sample(rng);
    }
    p.min_velocity = Some(vmin);
    p.min_acceleration = Some(amin);
    p
}
