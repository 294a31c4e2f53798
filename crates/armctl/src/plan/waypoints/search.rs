//! The search over the pass-through velocities (and accelerations): the chain of sections,
//! the one-dimensional searches, the descent and the random steps.

use super::*;

/// The points, velocities and (third order) accelerations of a chain being optimised.
pub(super) struct Chain<'p> {
    pub(super) base: &'p AnyDofProblem,
    pub(super) planner: Sections,
    /// positions of start, waypoints, target
    pub(super) points: [[f64; MAX_DOF]; MAX_SECTIONS + 1],
    /// velocities at those points
    pub(super) vel: [[f64; MAX_DOF]; MAX_SECTIONS + 1],
    /// accelerations at those points (third order; zeros in second)
    pub(super) acc: [[f64; MAX_DOF]; MAX_SECTIONS + 1],
    /// section durations (s), +inf where refused
    pub(super) times: [f64; MAX_SECTIONS],
    pub(super) sections: usize,
    pub(super) evaluations: usize,
}

impl Chain<'_> {
    pub(super) fn section_problem(
        &self,
        k: usize,
        v_in: &[f64; MAX_DOF],
        v_out: &[f64; MAX_DOF],
    ) -> AnyDofProblem {
        let mut p = *self.base;
        p.position = self.points[k];
        p.velocity = *v_in;
        p.target_position = self.points[k + 1];
        p.target_velocity = *v_out;
        p
    }
    /// Section `k` in third order from (v_in, a_in) to (v_out, a_out).
    pub(super) fn jerk_section(
        problem: &AnyDofJerkProblem,
        points: &[[f64; MAX_DOF]],
        k: usize,
        (v_in, a_in): (&[f64; MAX_DOF], &[f64; MAX_DOF]),
        (v_out, a_out): (&[f64; MAX_DOF], &[f64; MAX_DOF]),
    ) -> AnyDofJerkProblem {
        let mut p = *problem;
        p.position = points[k];
        p.velocity = *v_in;
        p.acceleration = *a_in;
        p.target_position = points[k + 1];
        p.target_velocity = *v_out;
        p.target_acceleration = *a_out;
        p
    }
    /// Section `k`'s duration with the given end velocities and accelerations (s), +inf where
    /// refused.
    pub(super) fn time_full(
        &mut self,
        k: usize,
        v_in: &[f64; MAX_DOF],
        a_in: &[f64; MAX_DOF],
        v_out: &[f64; MAX_DOF],
        a_out: &[f64; MAX_DOF],
    ) -> f64 {
        self.evaluations += 1;
        match &mut self.planner {
            Sections::Second { options, scratch } => {
                let p = {
                    let mut p = *self.base;
                    p.position = self.points[k];
                    p.velocity = *v_in;
                    p.target_position = self.points[k + 1];
                    p.target_velocity = *v_out;
                    p
                };
                match plan_any_dof_into(&p, options, scratch) {
                    Ok(()) => scratch.duration(),
                    Err(_) => f64::INFINITY,
                }
            }
            Sections::Third {
                problem,
                options,
                scratch,
            } => {
                let p = Self::jerk_section(problem, &self.points, k, (v_in, a_in), (v_out, a_out));
                match plan_jerk_any_dof_into(&p, options, scratch) {
                    Ok(()) => scratch.duration(),
                    Err(_) => f64::INFINITY,
                }
            }
        }
    }
    /// Section `k`'s duration with the given end velocities (s), its end accelerations the
    /// chain's; +inf where refused.
    pub(super) fn time_with(
        &mut self,
        k: usize,
        v_in: &[f64; MAX_DOF],
        v_out: &[f64; MAX_DOF],
    ) -> f64 {
        let (a_in, a_out) = (self.acc[k], self.acc[k + 1]);
        self.time_full(k, v_in, &a_in, v_out, &a_out)
    }
    pub(super) fn all_times(&mut self) -> f64 {
        let mut total = 0.0;
        for k in 0..self.sections {
            let (a, b) = (self.vel[k], self.vel[k + 1]);
            self.times[k] = self.time_with(k, &a, &b);
            total += self.times[k];
        }
        total
    }
    /// The two sections beside waypoint point `k` with joint `j`'s acceleration there set to
    /// `a` (third order).
    pub(super) fn pair_acc(&mut self, k: usize, j: usize, a: f64) -> (f64, f64) {
        let mut w = self.acc[k];
        w[j] = a;
        let (v0, vk, v2) = (self.vel[k - 1], self.vel[k], self.vel[k + 1]);
        let (a0, a2) = (self.acc[k - 1], self.acc[k + 1]);
        let t0 = self.time_full(k - 1, &v0, &a0, &vk, &w);
        if t0 == f64::INFINITY {
            return (t0, t0);
        }
        (t0, self.time_full(k, &vk, &w, &v2, &a2))
    }
    pub(super) fn total(&self) -> f64 {
        self.times[..self.sections].iter().sum()
    }
    /// The two sections beside waypoint point `k` with joint `j`'s velocity there set to `v`.
    pub(super) fn pair(&mut self, k: usize, j: usize, v: f64) -> (f64, f64) {
        let mut w = self.vel[k];
        w[j] = v;
        self.pair_vec(k, &w)
    }
    /// The two sections beside waypoint point `k` with the velocities there set to `w`.
    pub(super) fn pair_vec(&mut self, k: usize, w: &[f64; MAX_DOF]) -> (f64, f64) {
        let w = *w;
        let (a, b) = (self.vel[k - 1], self.vel[k + 1]);
        let t0 = self.time_with(k - 1, &a, &w);
        if t0 == f64::INFINITY {
            return (t0, t0);
        }
        (t0, self.time_with(k, &w, &b))
    }
}

pub(super) fn lower_velocity(p: &AnyDofProblem, j: usize) -> f64 {
    p.min_velocity.map_or(-p.max_velocity[j], |m| m[j])
}
pub(super) fn lower_acceleration(p: &AnyDofProblem, j: usize) -> f64 {
    p.min_acceleration.map_or(-p.max_acceleration[j], |m| m[j])
}

/// The least of `f` (a pair of section durations, summed) over [`lo`, `hi`]: a grid of
/// [`GRID`] + 1 points and rest, then golden-section steps in the bracket around the best; the
/// current value `cur` (its point and durations) is kept unless something is strictly shorter.
pub(super) fn search_1d(
    lo: f64,
    hi: f64,
    cur: (f64, (f64, f64)),
    mut f: impl FnMut(f64) -> (f64, f64),
) -> (f64, (f64, f64)) {
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut bv, mut bpair) = cur;
    let mut bt = bpair.0 + bpair.1;
    let mut grid = [0.0; GRID + 1];
    let mut ib = usize::MAX;
    for (i, g) in grid.iter_mut().enumerate() {
        *g = if i == GRID {
            hi
        } else {
            lo + (hi - lo) * (i as f64 / GRID as f64)
        };
        let pr = f(*g);
        if pr.0 + pr.1 < bt {
            (bv, bt, bpair, ib) = (*g, pr.0 + pr.1, pr, i);
        }
    }
    if lo < 0.0 && hi > 0.0 && bv != 0.0 {
        let pr = f(0.0);
        if pr.0 + pr.1 < bt {
            (bv, bt, bpair, ib) = (0.0, pr.0 + pr.1, pr, usize::MAX);
        }
    }
    // bracket around the best grid point, or around the current value
    let (mut a, mut b) = if ib != usize::MAX {
        (grid[ib.saturating_sub(1)], grid[(ib + 1).min(GRID)])
    } else {
        let h = (hi - lo) / GRID as f64;
        ((bv - h).max(lo), (bv + h).min(hi))
    };
    let mut x1 = b - phi * (b - a);
    let mut x2 = a + phi * (b - a);
    let mut p1 = f(x1);
    let mut p2 = f(x2);
    for _ in 0..GOLDEN_STEPS {
        for (x, p) in [(x1, p1), (x2, p2)] {
            if p.0 + p.1 < bt {
                (bv, bt, bpair) = (x, p.0 + p.1, p);
            }
        }
        if p1.0 + p1.1 <= p2.0 + p2.1 {
            b = x2;
            (x2, p2) = (x1, p1);
            x1 = b - phi * (b - a);
            p1 = f(x1);
        } else {
            a = x1;
            (x1, p1) = (x2, p2);
            x2 = a + phi * (b - a);
            p2 = f(x2);
        }
    }
    for (x, p) in [(x1, p1), (x2, p2)] {
        if p.0 + p.1 < bt {
            (bv, bt, bpair) = (x, p.0 + p.1, p);
        }
    }
    let _ = bt;
    (bv, bpair)
}

/// Coordinate descent over the free pass-through velocities of `c` (module documentation,
/// step 2), from its current velocities and durations.
pub(super) fn descend(c: &mut Chain<'_>, wps: &[Waypoint], sweeps: usize) {
    let base = c.base;
    let n = base.dof;
    let sections = c.sections;
    let free = |k: usize| k >= 1 && k < sections && wps[k - 1].velocity.is_none();
    for _ in 0..sweeps {
        let before = c.total();
        for k in 1..sections {
            if !free(k) {
                continue;
            }
            for j in 0..n {
                // beyond the speed reachable from either neighbour's state over the distance
                // to it, a section must add motion to build up speed: searched no further
                let (vlo, vhi) = (lower_velocity(base, j), base.max_velocity[j]);
                let a_big = base.max_acceleration[j].max(-lower_acceleration(base, j));
                let reach = |v: f64, d: f64| (v * v + 2.0 * a_big * d.abs()).sqrt();
                let r = reach(c.vel[k - 1][j], c.points[k][j] - c.points[k - 1][j])
                    .max(reach(c.vel[k + 1][j], c.points[k + 1][j] - c.points[k][j]));
                let (lo, hi) = (vlo.max(-r), vhi.min(r));
                if !(lo < hi) || !lo.is_finite() || !hi.is_finite() {
                    continue;
                }
                let cur = (c.vel[k][j], (c.times[k - 1], c.times[k]));
                let (bv, bpair) = search_1d(lo, hi, cur, |v| c.pair(k, j, v));
                c.vel[k][j] = bv;
                (c.times[k - 1], c.times[k]) = bpair;
                // third order: the joint's acceleration there, over its acceleration range
                if matches!(c.planner, Sections::Third { .. }) {
                    let (alo, ahi) = (lower_acceleration(base, j), base.max_acceleration[j]);
                    if alo < ahi && alo.is_finite() && ahi.is_finite() {
                        let cur = (c.acc[k][j], (c.times[k - 1], c.times[k]));
                        let (ba, bpair) = search_1d(alo, ahi, cur, |a| c.pair_acc(k, j, a));
                        c.acc[k][j] = ba;
                        (c.times[k - 1], c.times[k]) = bpair;
                    }
                }
            }
            // the joints together: the waypoint's velocities scaled by one factor, what a
            // section that several joints govern needs and one joint at a time cannot find
            let w = c.vel[k];
            let mut top = 4.0f64;
            for j in 0..n {
                let (vlo, vhi) = (lower_velocity(base, j), base.max_velocity[j]);
                let lim = if w[j] > 0.0 {
                    vhi / w[j]
                } else if w[j] < 0.0 {
                    vlo / w[j]
                } else {
                    f64::INFINITY
                };
                top = top.min(lim);
            }
            if w[..n].iter().any(|&x| x != 0.0) && top > 0.0 && top.is_finite() {
                let cur = (1.0, (c.times[k - 1], c.times[k]));
                let (f, bpair) = search_1d(0.0, top, cur, |f| {
                    let mut x = w;
                    for v in x[..n].iter_mut() {
                        *v *= f;
                    }
                    c.pair_vec(k, &x)
                });
                for v in c.vel[k][..n].iter_mut() {
                    *v *= f;
                }
                (c.times[k - 1], c.times[k]) = bpair;
            }
        }
        if !(c.total() < before) {
            break;
        }
    }
}

/// Random steps of all of one waypoint's velocities at once (the waypoints in turn, each joint
/// moved uniformly within ±σ of its velocity range, σ widened on success and narrowed on
/// failure), kept when they shorten the total: what one variable at a time cannot find where a
/// section is governed by several joints. The numbers come from a fixed xorshift sequence, so
/// the result is deterministic.
pub(super) fn perturb(c: &mut Chain<'_>, wps: &[Waypoint], steps: usize) {
    let base = c.base;
    let n = base.dof;
    let free: usize = wps.iter().filter(|w| w.velocity.is_none()).count();
    if free == 0 {
        return;
    }
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut sigma = [0.25; MAX_WAYPOINTS + 1];
    let mut k = 0;
    for _ in 0..steps * free {
        // next free waypoint point (1 ..= waypoints)
        loop {
            k = k % wps.len() + 1;
            if wps[k - 1].velocity.is_none() {
                break;
            }
        }
        let mut w = c.vel[k];
        for j in 0..n {
            let (lo, hi) = (lower_velocity(base, j), base.max_velocity[j]);
            let x = w[j] + uniform() * sigma[k] * 0.5 * (hi - lo);
            w[j] = x.clamp(lo, hi);
        }
        let pr = c.pair_vec(k, &w);
        if pr.0 + pr.1 < c.times[k - 1] + c.times[k] {
            c.vel[k] = w;
            (c.times[k - 1], c.times[k]) = pr;
            sigma[k] = (sigma[k] * 1.5).min(1.0);
        } else {
            sigma[k] = (sigma[k] * 0.85).max(1e-4);
        }
    }
}

impl<'p> Chain<'p> {
    /// The chain from `base`'s start through `wps` to its target, at rest at the free
    /// waypoints (accelerations zero; third order: the start's and the target's at the ends).
    pub(super) fn new(base: &'p AnyDofProblem, planner: Sections, wps: &[Waypoint]) -> Self {
        let sections = wps.len() + 1;
        let mut c = Chain {
            base,
            planner,
            points: [[0.0; MAX_DOF]; MAX_SECTIONS + 1],
            vel: [[0.0; MAX_DOF]; MAX_SECTIONS + 1],
            acc: [[0.0; MAX_DOF]; MAX_SECTIONS + 1],
            times: [0.0; MAX_SECTIONS],
            sections,
            evaluations: 0,
        };
        c.points[0] = base.position;
        c.vel[0] = base.velocity;
        for (k, wp) in wps.iter().enumerate() {
            c.points[k + 1] = wp.position;
            c.vel[k + 1] = wp.velocity.unwrap_or([0.0; MAX_DOF]);
        }
        c.points[sections] = base.target_position;
        c.vel[sections] = base.target_velocity;
        if let Sections::Third { problem, .. } = &c.planner {
            c.acc[0] = problem.acceleration;
            c.acc[sections] = problem.target_acceleration;
        }
        c
    }
}

/// The pass-through velocities (and, third order, accelerations) of `c` chosen (module
/// documentation: the guesses, the descent, the random steps); false where not even the
/// guesses could be planned (the velocities are then the at-rest chain's).
pub(super) fn choose(c: &mut Chain<'_>, wps: &[Waypoint], options: &WaypointOptions) -> bool {
    let base = c.base;
    let n = base.dof;
    let sections = c.sections;
    let free = |k: usize| k >= 1 && k < sections && wps[k - 1].velocity.is_none();

    // guess 1: at rest at every free waypoint
    let rest_total = c.all_times();
    let rest_times = c.times;
    let rest_vel = c.vel;
    let mut best = (rest_total, c.vel, c.times);

    // guesses 2 and 3: the braking speed, and it capped by the neighbouring mean speeds
    if wps.iter().any(|w| w.velocity.is_none()) {
        for capped in [false, true] {
            for k in 1..sections {
                if !free(k) {
                    continue;
                }
                for j in 0..n {
                    let d1 = c.points[k][j] - c.points[k - 1][j];
                    let d2 = c.points[k + 1][j] - c.points[k][j];
                    let mut v = 0.0;
                    if d1 * d2 > 0.0 {
                        let (up, dn) = (base.max_acceleration[j], -lower_acceleration(base, j));
                        let (lim, acc_from, stop) = if d1 > 0.0 {
                            (base.max_velocity[j], up, dn)
                        } else {
                            (-lower_velocity(base, j), dn, up)
                        };
                        let mut s = lim
                            .min((2.0 * acc_from * d1.abs()).sqrt())
                            .min((2.0 * stop * d2.abs()).sqrt());
                        if capped {
                            let m = d1.abs() / rest_times[k - 1] + d2.abs() / rest_times[k];
                            s = s.min(m);
                        }
                        v = if d1 > 0.0 { s } else { -s };
                    }
                    // a NaN from a bad limit stays at rest: the section reports the limit
                    c.vel[k][j] = if v.is_finite() { v } else { 0.0 };
                }
            }
            let t = c.all_times();
            if t < best.0 {
                best = (t, c.vel, c.times);
            }
            c.vel = rest_vel;
        }
    }
    if best.0 == f64::INFINITY {
        c.vel = rest_vel;
        return false;
    }
    // coordinate descent from the best guess, then random steps of whole waypoints, then
    // descent again
    (c.vel, c.times) = (best.1, best.2);
    let sweeps = options.sweeps.min(MAX_SWEEPS);
    if sweeps > 0 {
        descend(c, wps, sweeps);
        let before = c.total();
        perturb(c, wps, RANDOM_STEPS);
        if c.total() < before {
            descend(c, wps, sweeps);
        }
    }
    true
}
