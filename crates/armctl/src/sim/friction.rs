//! Dry friction with stiction, solved at the velocity level over one time step, for several
//! coupled coordinates at once (the stuck-set scheme described in the module doc of
//! [`crate::sim`]).

use crate::linalg::{cholesky, cholesky_solve, ix, Mat};
use crate::MAX_DOF;

/// The dry-friction levels of one coordinate, all magnitudes at the joint side (N·m or N).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct DryFriction {
    /// Kinetic friction while moving in the positive direction.
    pub kinetic_pos: f64,
    /// Kinetic friction while moving in the negative direction.
    pub kinetic_neg: f64,
    /// Largest holding torque against a push in the positive direction (breakaway).
    pub hold_pos: f64,
    /// Largest holding torque against a push in the negative direction (breakaway).
    pub hold_neg: f64,
}

impl DryFriction {
    /// No dry friction at all: the coordinate never sticks.
    pub fn is_none(&self) -> bool {
        self.kinetic_pos == 0.0
            && self.kinetic_neg == 0.0
            && self.hold_pos == 0.0
            && self.hold_neg == 0.0
    }
    fn kinetic(&self, direction: f64) -> f64 {
        if direction > 0.0 {
            self.kinetic_pos
        } else {
            self.kinetic_neg
        }
    }
}

/// Solve the dry-friction torques `f` for one step of length `h` (s).
///
/// * `w` — inverse inertia coupling the `n` coordinates (kg⁻¹·m⁻², row-major, stride `MAX_DOF`):
///   a friction torque `f` changes the velocities by `h·w·f`;
/// * `v` — velocities at the start of the step; `v_free` — velocities at its end under every
///   torque but dry friction (rad/s);
/// * `stuck` — in: which coordinates were stuck; out: which are stuck after this step (their
///   end velocity is exactly zero once the caller applies `f` and zeroes them).
///
/// Work is bounded: one prediction pass and at most `n` releases, each a Cholesky solve of at
/// most `n×n`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve(
    n: usize,
    w: &Mat,
    v: &[f64],
    v_free: &[f64],
    dry: &[DryFriction],
    h: f64,
    stuck: &mut [bool],
    f: &mut [f64],
    a: &mut Mat,
) {
    let mut cand = [false; MAX_DOF];
    // 1. Sliding coordinates feel kinetic friction against their motion; resting ones are
    //    candidates for sticking.
    for i in 0..n {
        f[i] = 0.0;
        if dry[i].is_none() {
            stuck[i] = false;
            continue;
        }
        if stuck[i] || v[i] == 0.0 {
            cand[i] = true;
        } else {
            let d = v[i].signum();
            f[i] = -d * dry[i].kinetic(d);
        }
    }
    // 2. A sliding coordinate whose kinetic friction would carry it through zero within the
    //    step comes to rest in it, and becomes a candidate too.
    for i in 0..n {
        if cand[i] || dry[i].is_none() {
            continue;
        }
        let mut vp = v_free[i];
        for j in 0..n {
            vp += h * w[ix(i, j)] * f[j];
        }
        if vp * v[i] <= 0.0 {
            cand[i] = true;
        }
    }
    for i in 0..n {
        if cand[i] {
            f[i] = 0.0;
        }
    }
    // 3. Hold the candidates at zero velocity together; release the one whose holding torque
    //    most exceeds its breakaway, and repeat.
    let mut idx = [0usize; MAX_DOF];
    for _ in 0..=n {
        let mut m = 0;
        for i in 0..n {
            if cand[i] {
                idx[m] = i;
                m += 1;
            }
        }
        if m == 0 {
            break;
        }
        let mut rhs = [0.0; MAX_DOF];
        for (r, &i) in idx[..m].iter().enumerate() {
            for (c, &j) in idx[..m].iter().enumerate() {
                a[ix(r, c)] = w[ix(i, j)];
            }
            let mut s = -v_free[i] / h;
            for j in 0..n {
                if !cand[j] {
                    s -= w[ix(i, j)] * f[j];
                }
            }
            rhs[r] = s;
        }
        if cholesky(a, m, MAX_DOF).is_err() {
            // A coordinate without inertia cannot be held by a finite torque; let all slide.
            for &i in &idx[..m] {
                cand[i] = false;
                let push = v_free[i].signum();
                f[i] = -push * dry[i].kinetic(push);
            }
            break;
        }
        cholesky_solve(a, m, MAX_DOF, &mut rhs);
        let mut worst = 1.0 + 1e-12;
        let mut worst_at = usize::MAX;
        for (r, &i) in idx[..m].iter().enumerate() {
            let need = rhs[r];
            f[i] = need;
            // A positive holding torque resists a negative push, and the reverse.
            let cap = if need > 0.0 {
                dry[i].hold_neg
            } else {
                dry[i].hold_pos
            };
            let ratio = if cap > 0.0 {
                need.abs() / cap
            } else if need != 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            if ratio > worst {
                worst = ratio;
                worst_at = i;
            }
        }
        if worst_at == usize::MAX {
            break;
        }
        // Breakaway: it slides in the direction it is pushed, against kinetic friction.
        let i = worst_at;
        let push = -f[i].signum();
        cand[i] = false;
        f[i] = -push * dry[i].kinetic(push);
    }
    stuck[..n].copy_from_slice(&cand[..n]);
}

/// The same as [`solve`] for one coordinate coupled to no other: inverse inertia `w`
/// (kg⁻¹·m⁻²), velocity `v` and free velocity `v_free` (rad/s); returns the friction torque.
#[inline]
pub(crate) fn solve_one(
    w: f64,
    v: f64,
    v_free: f64,
    dry: &DryFriction,
    h: f64,
    stuck: &mut bool,
) -> f64 {
    if dry.is_none() {
        *stuck = false;
        return 0.0;
    }
    let mut cand = *stuck || v == 0.0;
    if !cand {
        let d = v.signum();
        let f = -d * dry.kinetic(d);
        if (v_free + h * w * f) * v > 0.0 {
            *stuck = false;
            return f;
        }
        cand = true;
    }
    debug_assert!(cand);
    let need = -v_free / (h * w);
    let cap = if need > 0.0 {
        dry.hold_neg
    } else {
        dry.hold_pos
    };
    if need.abs() <= cap * (1.0 + 1e-12) {
        *stuck = true;
        need
    } else {
        *stuck = false;
        let push = -need.signum();
        -push * dry.kinetic(push)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag(vals: &[f64]) -> Mat {
        let mut w = [0.0; MAX_DOF * MAX_DOF];
        for (i, v) in vals.iter().enumerate() {
            w[ix(i, i)] = *v;
        }
        w
    }
    const D: DryFriction = DryFriction {
        kinetic_pos: 1.0,
        kinetic_neg: 1.0,
        hold_pos: 1.5,
        hold_neg: 1.5,
    };

    #[test]
    fn a_push_below_breakaway_is_held_and_one_above_slides() {
        let h = 1e-3;
        let w = diag(&[2.0, 2.0]);
        // Pushes of 1.4 and 1.6 N·m from rest: v_free = h·w·τ.
        let vf = [h * 2.0 * 1.4, -h * 2.0 * 1.6];
        let mut stuck = [true, true];
        let mut f = [0.0; 2];
        solve(
            2,
            &w,
            &[0.0, 0.0],
            &vf,
            &[D, D],
            h,
            &mut stuck,
            &mut f,
            &mut [0.0; MAX_DOF * MAX_DOF],
        );
        assert_eq!(stuck, [true, false]);
        assert!((f[0] + 1.4).abs() < 1e-12);
        assert_eq!(f[1], 1.0);
    }

    #[test]
    fn coupled_coordinates_are_held_together() {
        // Coupling: a push on 0 alone would drag 1 along; holding 0 needs no torque on 1.
        let h = 1e-3;
        let mut w = diag(&[2.0, 1.0]);
        w[ix(0, 1)] = 0.5;
        w[ix(1, 0)] = 0.5;
        let tau = [1.2, 0.0];
        let vf = [h * (2.0 * tau[0]), h * (0.5 * tau[0])];
        let mut stuck = [true, true];
        let mut f = [0.0; 2];
        solve(
            2,
            &w,
            &[0.0, 0.0],
            &vf,
            &[D, D],
            h,
            &mut stuck,
            &mut f,
            &mut [0.0; MAX_DOF * MAX_DOF],
        );
        assert_eq!(stuck, [true, true]);
        assert!((f[0] + 1.2).abs() < 1e-12 && f[1].abs() < 1e-12, "{f:?}");
    }

    #[test]
    fn the_single_coordinate_solve_agrees_with_the_coupled_one() {
        let h = 1e-3;
        let dry = DryFriction {
            kinetic_pos: 1.0,
            kinetic_neg: 0.7,
            hold_pos: 1.5,
            hold_neg: 1.1,
        };
        let mut k = 0u64;
        for &v in &[0.0, 1e-4, -1e-4, 0.3, -0.3] {
            for &tau in &[0.0, 0.5, -0.5, 1.2, -1.2, 2.0, -2.0, 40.0] {
                for &stuck0 in &[false, true] {
                    let w = 2.0 + (k % 3) as f64;
                    k += 1;
                    let vf = v + h * w * tau;
                    let mut wm = [0.0; MAX_DOF * MAX_DOF];
                    wm[ix(0, 0)] = w;
                    let (mut s1, mut f1) = ([stuck0 && v == 0.0], [0.0]);
                    solve(
                        1,
                        &wm,
                        &[v],
                        &[vf],
                        &[dry],
                        h,
                        &mut s1,
                        &mut f1,
                        &mut [0.0; MAX_DOF * MAX_DOF],
                    );
                    let mut s2 = stuck0 && v == 0.0;
                    let f2 = solve_one(w, v, vf, &dry, h, &mut s2);
                    assert_eq!(s1[0], s2, "v {v} tau {tau}");
                    assert!(
                        (f1[0] - f2).abs() < 1e-12,
                        "v {v} tau {tau}: {} vs {f2}",
                        f1[0]
                    );
                }
            }
        }
    }

    #[test]
    fn a_sliding_coordinate_that_would_reverse_comes_to_rest() {
        let h = 1e-3;
        let w = diag(&[1.0]);
        let v = [0.0005];
        let vf = [0.0005];
        let mut stuck = [false];
        let mut f = [0.0];
        solve(
            1,
            &w,
            &v,
            &vf,
            &[D],
            h,
            &mut stuck,
            &mut f,
            &mut [0.0; MAX_DOF * MAX_DOF],
        );
        assert!(stuck[0]);
        assert!((vf[0] + h * f[0]).abs() < 1e-15);
    }
}
