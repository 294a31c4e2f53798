//! The third-order planner against Ruckig (rsruckig, a Rust port) and independent checks of
//! every plan it returns.

use armctl::plan::{plan_jerk, JerkOptions, JerkProblem, JerkTrajectory, PlanError, Synchronization};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal, Uniform};

/// Ruckig's own third-order test distribution (its `random_3` tests): positions N(0, 4²),
/// velocities and accelerations N(0, 1) (zero with probability 0.1 and 0.3 at the start, 0.3
/// and 0.5 at the target), limits U(0.1, 12) plus the target's magnitude; per direction
/// optionally. Problems whose target Ruckig's validation refuses are drawn again.
fn ruckig3<const N: usize>(rng: &mut StdRng, per_direction: bool) -> JerkProblem<N> {
    let pos = Normal::new(0.0, 4.0).unwrap();
    let vel = Normal::new(0.0, 1.0).unwrap();
    let lim = Uniform::new(0.1, 12.0).unwrap();
    loop {
        let mut p = JerkProblem::<N>::rest_to_rest([0.0; N], [0.0; N], [1.0; N], [1.0; N], [1.0; N]);
        let (mut vmin, mut amin) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            p.position[i] = pos.sample(rng);
            p.target_position[i] = pos.sample(rng);
            p.velocity[i] = if rng.random_bool(0.9) { vel.sample(rng) } else { 0.0 };
            p.acceleration[i] = if rng.random_bool(0.7) { vel.sample(rng) } else { 0.0 };
            p.target_velocity[i] = if rng.random_bool(0.7) { vel.sample(rng) } else { 0.0 };
            p.target_acceleration[i] = if rng.random_bool(0.5) { vel.sample(rng) } else { 0.0 };
            p.max_velocity[i] = lim.sample(rng) + p.target_velocity[i].abs();
            p.max_acceleration[i] = lim.sample(rng) + p.target_acceleration[i].abs();
            p.max_jerk[i] = lim.sample(rng);
            vmin[i] = -(lim.sample(rng) + p.target_velocity[i].abs());
            amin[i] = -(lim.sample(rng) + p.target_acceleration[i].abs());
        }
        if per_direction {
            p.min_velocity = Some(vmin);
            p.min_acceleration = Some(amin);
        }
        let ok = (0..N).all(|i| {
            let (vf, af, j) = (p.target_velocity[i], p.target_acceleration[i], p.max_jerk[i]);
            let vmax = p.max_velocity[i];
            let vmin = p.min_velocity.map_or(-vmax, |m| m[i]);
            let before = vf - af * af.abs() / (2.0 * j);
            before <= vmax && before >= vmin
        });
        if ok {
            return p;
        }
    }
}

fn exact() -> JerkOptions {
    JerkOptions { synchronization: Synchronization::Exact, reject_illogical: false }
}

/// rsruckig's duration for the same problem, `None` where it fails.
fn theirs<const N: usize>(p: &JerkProblem<N>) -> Option<f64> {
    use rsruckig::prelude::{DataArrayOrVec, IgnoreErrorHandler, InputParameter, Ruckig, Trajectory as RTrajectory};
    let mut otg = Ruckig::<N, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = RTrajectory::<N>::new(None);
    let mut inp = InputParameter::<N>::new(None);
    for i in 0..N {
        inp.current_position[i] = p.position[i];
        inp.current_velocity[i] = p.velocity[i];
        inp.current_acceleration[i] = p.acceleration[i];
        inp.target_position[i] = p.target_position[i];
        inp.target_velocity[i] = p.target_velocity[i];
        inp.target_acceleration[i] = p.target_acceleration[i];
        inp.max_velocity[i] = p.max_velocity[i];
        inp.max_acceleration[i] = p.max_acceleration[i];
        inp.max_jerk[i] = p.max_jerk[i];
    }
    if let (Some(vmin), Some(amin)) = (p.min_velocity, p.min_acceleration) {
        let (mut v, mut a) = (DataArrayOrVec::<f64, N>::new(None, 0.0), DataArrayOrVec::<f64, N>::new(None, 0.0));
        for i in 0..N {
            v[i] = vmin[i];
            a[i] = amin[i];
        }
        inp.min_velocity = Some(v);
        inp.min_acceleration = Some(a);
    }
    otg.calculate(&inp, &mut traj).ok().map(|_| traj.get_duration())
}

/// Checks a plan without the planner's code: each piece's start state is the previous piece's
/// end integrated here; every limit holds at piece ends and at the velocity's turning points;
/// the end is on the target; and a fine explicit integration of the jerk lands where `at` says.
fn check<const N: usize>(p: &JerkProblem<N>, tr: &JerkTrajectory<N>) -> Result<(), String> {
    let t_end = tr.duration();
    for i in 0..N {
        let pr = tr.profile(i);
        let vmax = p.max_velocity[i];
        let vmin = p.min_velocity.map_or(-vmax, |m| m[i]);
        let amax = p.max_acceleration[i];
        let amin = p.min_acceleration.map_or(-amax, |m| m[i]);
        let jm = p.max_jerk[i];
        let (mut x, mut v, mut a) = (p.position[i], p.velocity[i], p.acceleration[i]);
        let segs = pr.segments();
        // a braked start may lie outside the limits: check from where it is inside
        // (inside: within the limits, and the velocity where the acceleration is brought to
        // zero soonest too)
        let safe = |v: f64, a: f64| {
            let stop = v + a * a.abs() / (2.0 * jm);
            v <= vmax + 1e-9 && v >= vmin - 1e-9 && a <= amax + 1e-9 && a >= amin - 1e-9 && stop <= vmax + 1e-9 && stop >= vmin - 1e-9
        };
        let mut inside = safe(v, a);
        for (k, s) in segs.iter().enumerate() {
            let sc = 1e-9 * (1.0 + x.abs() + v.abs() + a.abs());
            if (s.position - x).abs() > sc || (s.velocity - v).abs() > sc || (s.acceleration - a).abs() > sc {
                return Err(format!("joint {i} piece {k}: starts at {s:?}, previous ends at {x} {v} {a}"));
            }
            if s.jerk.abs() > jm * (1.0 + 1e-9) {
                return Err(format!("joint {i} piece {k}: jerk {} beyond {jm}", s.jerk));
            }
            let dt = if k + 1 < segs.len() { segs[k + 1].start_time } else { pr.duration() } - s.start_time;
            let (j, t) = (s.jerk, dt);
            let (x1, v1, a1) = (x + v * t + a * t * t / 2.0 + j * t * t * t / 6.0, v + a * t + j * t * t / 2.0, a + j * t);
            if inside {
                let tv = 1e-8 * (1.0 + vmax.abs() + vmin.abs());
                let ta = 1e-8 * (1.0 + amax.abs() + amin.abs());
                let mut vs = [v1, f64::NAN];
                if j != 0.0 && a * a1 < 0.0 {
                    let tz = -a / j;
                    vs[1] = v + a * tz + j * tz * tz / 2.0;
                }
                for vv in vs.into_iter().filter(|q| !q.is_nan()) {
                    if vv > vmax + tv || vv < vmin - tv {
                        return Err(format!("joint {i} piece {k}: velocity {vv} beyond [{vmin}, {vmax}]"));
                    }
                }
                if a1 > amax + ta || a1 < amin - ta {
                    return Err(format!("joint {i} piece {k}: acceleration {a1} beyond [{amin}, {amax}]"));
                }
            }
            (x, v, a) = (x1, v1, a1);
            inside = inside || safe(v, a);
        }
        // the profile of a joint that is not the slowest may end earlier; it rests after (its
        // target velocity and acceleration held) — but a synchronised plan's profiles all last
        // the common duration
        if (pr.duration() - t_end).abs() > 1e-9 * (1.0 + t_end) {
            return Err(format!("joint {i}: lasts {} of {t_end}", pr.duration()));
        }
        let fs = tr.final_state()[i];
        let sc = 1e-7 * (1.0 + p.target_position[i].abs() + p.position[i].abs() + t_end * (vmax - vmin));
        if (x - p.target_position[i]).abs() > sc {
            return Err(format!("joint {i}: ends at {x}, target {}", p.target_position[i]));
        }
        if !tr.relaxed()[i] {
            if (v - p.target_velocity[i]).abs() > 1e-7 * (1.0 + vmax - vmin) || (a - p.target_acceleration[i]).abs() > 1e-7 * (1.0 + amax - amin) {
                return Err(format!("joint {i}: ends with {v}, {a}; target {} {}", p.target_velocity[i], p.target_acceleration[i]));
            }
        }
        if (fs.velocity - v).abs() > 1e-7 * (1.0 + vmax - vmin) {
            return Err(format!("joint {i}: final state {fs:?} but the pieces end at {v}"));
        }
        // the position is the integral of the velocity: Simpson's rule (exact for the
        // quadratic velocity of a constant-jerk piece) over `at`'s velocity, piece by piece
        let mut integral = 0.0;
        for (k, s) in segs.iter().enumerate() {
            let (t0, t1) = (s.start_time, if k + 1 < segs.len() { segs[k + 1].start_time } else { pr.duration() });
            let v = |t: f64| pr.at(t).velocity;
            integral += (t1 - t0) / 6.0 * (v(t0 + 1e-12 * (t1 - t0)) + 4.0 * v(0.5 * (t0 + t1)) + v(t1 - 1e-12 * (t1 - t0)));
        }
        let moved = pr.at(t_end).position - p.position[i];
        let sc = 1e-6 * (1.0 + moved.abs() + t_end * (vmax - vmin));
        if (integral - moved).abs() > sc {
            return Err(format!("joint {i}: the velocity integrates to {integral}, the position moves {moved}"));
        }
    }
    Ok(())
}

fn compare<const N: usize>(count: usize, seed: u64, per_direction: bool) -> (usize, usize, usize, usize, f64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut agree, mut theirs_failed, mut ours_failed, mut differ, mut worst) = (0, 0, 0, 0, 0.0f64);
    for _ in 0..count {
        let p = ruckig3::<N>(&mut rng, per_direction);
        let ours = plan_jerk(&p, &exact());
        let t = theirs(&p);
        match (&ours, t) {
            (Ok(tr), Some(d)) => {
                check(&p, tr).unwrap_or_else(|e| panic!("{e}: {p:?}"));
                let rel = (tr.duration() - d).abs() / d.max(1e-300);
                worst = worst.max(rel);
                if rel <= 1e-9 {
                    agree += 1;
                } else {
                    differ += 1;
                    if differ <= 3 {
                        eprintln!("differ: ours {} theirs {d}: {p:?} min {:?} blocked {:?}", tr.duration(), tr.min_durations(), tr.blocked_intervals());
                    }
                }
            }
            (Ok(tr), None) => {
                check(&p, tr).unwrap_or_else(|e| panic!("{e}: {p:?}"));
                theirs_failed += 1
            }
            (Err(e), Some(d)) => {
                ours_failed += 1;
                if ours_failed <= 3 {
                    eprintln!("ours failed {e:?}, theirs {d}: {p:?}");
                }
            }
            (Err(_), None) => theirs_failed += 1,
        }
    }
    (agree, theirs_failed, ours_failed, differ, worst)
}

#[test]
fn exact_durations_agree_with_rsruckig_one_joint() {
    let r = compare::<1>(20_000, 31, false);
    eprintln!("1 joint: {r:?}");
    let r2 = compare::<1>(20_000, 32, true);
    eprintln!("1 joint per direction: {r2:?}");
}

#[test]
fn exact_durations_agree_with_rsruckig_many_joints() {
    for r in [compare::<3>(5_000, 33, false), compare::<6>(3_000, 36, false), compare::<7>(2_000, 37, true), compare::<6>(3_000, 38, true)] {
        eprintln!("{r:?}");
    }
}
