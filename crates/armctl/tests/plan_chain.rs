//! Chained calls with non-zero final velocities make one velocity-continuous motion.
#![allow(clippy::needless_range_loop)]

use armctl_support::plan_check;

use armctl::plan::{plan, PlanOptions, Problem, Shape, Synchronization};
use plan_check::integrate;

#[test]
fn ten_chained_calls_are_continuous() {
    let targets = [
        ([0.3, -0.2, 0.5], [0.4, -0.3, 0.2]),
        ([0.8, -0.6, 0.9], [0.5, -0.2, 0.1]),
        ([1.5, -0.7, 1.0], [0.2, 0.0, 0.0]),
        ([1.6, 0.1, 0.4], [0.0, 0.6, -0.5]),
        ([1.2, 0.7, -0.2], [-0.4, 0.3, -0.4]),
        ([0.7, 1.0, -0.6], [-0.5, 0.2, -0.1]),
        ([0.1, 1.1, -0.6], [-0.2, 0.0, 0.0]),
        ([0.0, 0.8, 0.2], [0.0, -0.3, 0.5]),
        ([0.5, 0.3, 0.9], [0.6, -0.4, 0.3]),
        ([1.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
    ];
    for sync in [Synchronization::Paper, Synchronization::Exact] {
        for shape in [Shape::Spread, Shape::Trapezoid] {
            let o = PlanOptions {
                synchronization: sync,
                shape,
                ..Default::default()
            };
            let mut prob =
                Problem::<3>::rest_to_rest([0.0; 3], [0.0; 3], [1.0, 0.8, 1.2], [2.0, 1.5, 3.0]);
            let mut t0 = 0.0;
            let mut prev_end: Option<[armctl::plan::JointState; 3]> = None;
            let mut total = 0.0;
            for (tp, tv) in targets {
                prob.target_position = tp;
                prob.target_velocity = tv;
                let tr = plan(&prob, &o).unwrap();
                let start = tr.at(0.0);
                if let Some(e) = prev_end {
                    for i in 0..3 {
                        assert!((e[i].position - start[i].position).abs() < 1e-12);
                        assert!((e[i].velocity - start[i].velocity).abs() < 1e-12);
                    }
                }
                // sampled finely, no velocity step inside a call (|Δv| ≤ amax·dt)
                let n = 400;
                let dt = tr.duration() / n as f64;
                let mut last = tr.at(0.0);
                for k in 1..=n {
                    let s = tr.at(k as f64 * dt);
                    for i in 0..3 {
                        assert!(
                            (s[i].velocity - last[i].velocity).abs()
                                <= prob.max_acceleration[i] * dt * (1.0 + 1e-9) + 1e-12
                        );
                    }
                    last = s;
                }
                // where the segments, integrated on their own, end: on the target, at the final
                // velocity the plan reports (not what `at` returns after the end, which is the
                // stored target)
                let mut end = [armctl::plan::JointState::default(); 3];
                for i in 0..3 {
                    let (p, v) = integrate(
                        tr.profile(i),
                        prob.position[i],
                        prob.velocity[i],
                        tr.duration(),
                    );
                    assert!(
                        (p - tp[i]).abs() < 1e-12,
                        "{sync:?} {shape:?} joint {i} ends at {p}, not {}",
                        tp[i]
                    );
                    assert!(
                        (v - tr.final_velocity()[i]).abs() < 1e-12,
                        "joint {i} ends at {v} rad/s"
                    );
                    end[i].position = p;
                    end[i].velocity = v;
                }
                // the next call starts from the final state the plan reports
                prob.position = tr.final_position();
                prob.velocity = tr.final_velocity();
                prev_end = Some(end);
                t0 += tr.duration();
                total += 1.0;
            }
            assert_eq!(total, 10.0);
            assert!(t0 > 0.0);
        }
    }
}
