use super::*;

/// Where a profile's segments, integrated from (p0, v0) with only their accelerations and start
/// times, put the joint at `t` (s): independent of the stored final state that `at` returns
/// after the end.
fn integrate(p: &Profile, p0: f64, v0: f64, t: f64) -> (f64, f64) {
    let segs = p.segments();
    let (mut pos, mut vel) = (p0, v0);
    for (i, s) in segs.iter().enumerate() {
        let end = segs.get(i + 1).map_or(t, |n| n.start_time).min(t);
        let dt = (end - s.start_time).max(0.0);
        pos += dt * (vel + 0.5 * s.acceleration * dt);
        vel += s.acceleration * dt;
    }
    (pos, vel)
}

/// Independent check of a profile: segment algebra, continuity, end state, limits.
fn check(p: &Profile, p0: f64, v0: f64, pf: f64, vf: f64, vm: f64, a: f64) {
    let segs = p.segments();
    let (lo, hi) = p.position_extrema();
    let pscale = p0
        .abs()
        .max(pf.abs())
        .max(lo.abs())
        .max(hi.abs())
        .max(1e-300);
    let vscale = v0.abs().max(vf.abs()).max(vm);
    let mut pos = p0;
    let mut vel = v0;
    let mut t = 0.0;
    for (i, s) in segs.iter().enumerate() {
        assert!(
            (s.start_time - t).abs() <= 1e-12 * p.duration().max(1e-300),
            "time gap at {i}"
        );
        assert!(
            (s.position - pos).abs() <= 1e-9 * pscale,
            "position jump at {i}"
        );
        assert!(
            (s.velocity - vel).abs() <= 1e-9 * vscale,
            "velocity step at {i}"
        );
        assert!(
            s.acceleration.abs() <= a * (1.0 + 1e-12),
            "acc {} > {a}",
            s.acceleration
        );
        let end = segs.get(i + 1).map_or(p.duration(), |n| n.start_time);
        let dt = end - s.start_time;
        pos = s.position + s.velocity * dt + 0.5 * s.acceleration * dt * dt;
        vel = s.velocity + s.acceleration * dt;
        if i > 0 || v0.abs() <= vm {
            assert!(vel.abs() <= vm * (1.0 + 1e-12), "speed {vel} > {vm}");
        }
        t = end;
    }
    assert!(
        (pos - pf).abs() <= 1e-9 * pscale,
        "end position {pos} vs {pf}"
    );
    assert!(
        (vel - vf).abs() <= 1e-9 * vscale,
        "end velocity {vel} vs {vf}"
    );
}

#[test]
fn worked_example_blocked_interval() {
    // distance 0.5, v0 = vf = 1, vmax = amax = 1
    let p = min_time_profile(0.0, 1.0, 0.5, 1.0, 1.0, 1.0).unwrap();
    assert!((p.duration() - 0.5).abs() < 1e-12, "{}", p.duration());
    check(&p, 0.0, 1.0, 0.5, 1.0, 1.0, 1.0);
    let lo = 2.0 * (1.0 - 0.5f64.sqrt());
    let hi = 2.0 * (1.0 + 0.5f64.sqrt());
    assert!(fixed_time_profile(0.0, 1.0, 0.5, 1.0, 1.0, 1.0, 0.58, Shape::Spread).is_ok());
    assert!(fixed_time_profile(0.0, 1.0, 0.5, 1.0, 1.0, 1.0, 0.6, Shape::Spread).is_err());
    assert!(fixed_time_profile(0.0, 1.0, 0.5, 1.0, 1.0, 1.0, 3.4, Shape::Trapezoid).is_err());
    assert!(fixed_time_profile(0.0, 1.0, 0.5, 1.0, 1.0, 1.0, 3.42, Shape::Trapezoid).is_ok());

    // second joint needing 0.894 s: rest to rest over 0.2 with amax 1 → 2·√0.2
    let mut prob = Problem::<2>::rest_to_rest([0.0; 2], [0.5, 0.2], [1.0; 2], [1.0; 2]);
    prob.velocity[0] = 1.0;
    prob.target_velocity[0] = 1.0;
    let t2 = 2.0 * 0.2f64.sqrt();
    let exact = plan(
        &prob,
        &PlanOptions {
            synchronization: Synchronization::Exact,
            ..Default::default()
        },
    )
    .unwrap();
    let b = exact.blocked_intervals()[0].unwrap();
    assert!(
        (b.0 - lo).abs() < 1e-12 && (b.1 - hi).abs() < 1e-12,
        "{b:?}"
    );
    assert!(
        (exact.duration() - hi).abs() < 1e-12,
        "{}",
        exact.duration()
    );
    assert_eq!(exact.relaxed(), [false, false]);
    for i in 0..2 {
        check(
            exact.profile(i),
            0.0,
            prob.velocity[i],
            prob.target_position[i],
            prob.target_velocity[i],
            1.0,
            1.0,
        );
    }
    let paper = plan(&prob, &PlanOptions::default()).unwrap();
    assert!((paper.duration() - t2).abs() < 1e-12);
    assert_eq!(paper.relaxed(), [true, false]);
    let w = paper.final_velocity()[0];
    assert!((0.0..1.0).contains(&w), "{w}");
    check(paper.profile(0), 0.0, 1.0, 0.5, w, 1.0, 1.0);
    // just enough: slow down and speed up at full acceleration, no slack
    let s = paper.profile(0).segments();
    assert!(s.iter().all(|s| s.acceleration.abs() == 1.0));
    // never reverses
    assert!(s.iter().all(|s| s.velocity >= 0.0));
    let (end, _) = integrate(paper.profile(0), 0.0, 1.0, t2);
    assert!((end - 0.5).abs() < 1e-12, "{end}");
}

#[test]
fn printed_k_formula_matches_construction_inside_parallelogram() {
    // accelerating and decelerating cases, distances between Y and X
    for &(v0, vf, a, t) in &[
        (0.2, 1.0, 2.0, 3.0),
        (1.0, 0.2, 2.0, 3.0),
        (-0.3, -0.9, 1.5, 2.0),
    ] {
        let big_v: f64 = vf - v0;
        let b = big_v.abs() / a;
        let dmin = v0 * t + big_v * b.min(2.0 * t - b) / 2.0;
        let dmax = v0 * t + big_v * b.max(2.0 * t - b) / 2.0;
        for k in 0..=10 {
            let d = dmin + (dmax - dmin) * k as f64 / 10.0;
            let p = fixed_time_profile(0.0, v0, d, vf, 5.0, a, t, Shape::Spread).unwrap();
            check(&p, 0.0, v0, d, vf, 5.0, a);
            let segs = p.segments();
            // turning point: start of the second segment (or the end, at the X/Y corners)
            // at a corner the turning point ends the full-slope change (X) or the hold (Y)
            let tk = if segs.len() == 2 && (k != 0 && k != 10) {
                segs[1].start_time
            } else if (segs[0].acceleration.abs() - a).abs() < 1e-9 {
                b
            } else {
                t - b
            };
            let printed =
                (t - 2.0 * b) * (2.0 * t - b - 2.0 * (d - t * v0) / big_v) / (2.0 * (t - b));
            let k_abscissa = tk - b;
            // the printed formula's K is the time from X, with B = |V|/amax
            let ok = (printed - k_abscissa).abs() < 1e-9 || (segs.len() < 2 && (k == 0 || k == 10));
            assert!(
                ok,
                "v0 {v0} vf {vf} d {d}: printed {printed} vs {k_abscissa}"
            );
            // velocity stays between v0 and vf: no over/undershoot
            for s in segs {
                assert!(s.velocity >= v0.min(vf) - 1e-12 && s.velocity <= v0.max(vf) + 1e-12);
            }
        }
        // with a signed B for a deceleration the printed formula is wrong
        if big_v < 0.0 {
            let bs = big_v / a;
            let d = dmin + 0.25 * (dmax - dmin);
            let p = fixed_time_profile(0.0, v0, d, vf, 5.0, a, t, Shape::Spread).unwrap();
            let tk = p.segments()[1].start_time;
            let printed =
                (t - 2.0 * bs) * (2.0 * t - bs - 2.0 * (d - t * v0) / big_v) / (2.0 * (t - bs));
            assert!((printed - (tk - bs)).abs() > 1e-3);
        }
    }
}

#[test]
fn rest_to_rest_spread_is_the_papers_triangle() {
    let p = fixed_time_profile(0.0, 0.0, 1.0, 0.0, 10.0, 10.0, 2.0, Shape::Spread).unwrap();
    check(&p, 0.0, 0.0, 1.0, 0.0, 10.0, 10.0);
    let s = p.segments();
    assert_eq!(s.len(), 2);
    assert!((s[1].start_time - 1.0).abs() < 1e-12);
    assert!((s[1].velocity - 1.0).abs() < 1e-12);
    // with a low velocity limit: plateau at vmax, equal slopes
    let p = fixed_time_profile(0.0, 0.0, 1.0, 0.0, 0.6, 10.0, 2.0, Shape::Spread).unwrap();
    check(&p, 0.0, 0.0, 1.0, 0.0, 0.6, 10.0);
    let s = p.segments();
    assert_eq!(s.len(), 3);
    assert!((s[0].acceleration + s[2].acceleration).abs() < 1e-12);
    assert!((s[1].velocity - 0.6).abs() < 1e-12);
}

#[test]
fn trapezoid_shape() {
    let p = fixed_time_profile(0.0, 0.0, 1.0, 0.0, 10.0, 2.0, 2.0, Shape::Trapezoid).unwrap();
    check(&p, 0.0, 0.0, 1.0, 0.0, 10.0, 2.0);
    let s = p.segments();
    assert_eq!(s.len(), 3);
    assert!(s[0].acceleration == 2.0 && s[1].acceleration == 0.0 && s[2].acceleration == -2.0);
}

#[test]
fn min_time_with_cruise_and_brake() {
    let p = min_time_profile(0.0, 0.0, 10.0, 0.0, 1.0, 1.0).unwrap();
    assert!((p.duration() - 11.0).abs() < 1e-12);
    check(&p, 0.0, 0.0, 10.0, 0.0, 1.0, 1.0);
    // start above the limit: braked to vmax first, no error
    let p = min_time_profile(0.0, 3.0, 10.0, 0.0, 1.0, 1.0).unwrap();
    check(&p, 0.0, 3.0, 10.0, 0.0, 1.0, 1.0);
    assert_eq!(p.segments()[0].acceleration, -1.0);
    assert!((p.segments()[1].start_time - 2.0).abs() < 1e-12);
}

#[test]
fn errors_are_typed() {
    let o = PlanOptions::default();
    let mut prob = Problem::<2>::rest_to_rest([0.0; 2], [1.0, 1.0], [1.0; 2], [1.0; 2]);
    prob.max_acceleration[1] = 0.0;
    let e = plan(&prob, &o).unwrap_err();
    assert_eq!(
        (e.joint(), e.kind()),
        (Some(1), PlanErrorKind::InvalidInput)
    );
    prob.max_acceleration[1] = 1.0;
    prob.target_position[0] = f64::NAN;
    assert!(matches!(
        plan(&prob, &o),
        Err(PlanError::NotFinite { joint: 0, .. })
    ));
    prob.target_position[0] = 1.0;
    prob.target_velocity[1] = -0.5;
    let e = plan(&prob, &o).unwrap_err();
    assert_eq!((e.joint(), e.kind()), (Some(1), PlanErrorKind::Illogical));
    assert!(e.to_string().contains("split"));
    prob.target_velocity[1] = 2.0;
    assert!(matches!(
        plan(&prob, &o),
        Err(PlanError::TargetVelocityOutOfReach { joint: 1, .. })
    ));
    prob.target_velocity[1] = 0.0;
    prob.max_position[0] = 0.5;
    assert!(matches!(
        plan(&prob, &o),
        Err(PlanError::TargetOutOfRange { joint: 0, .. })
    ));
    // braking the start velocity overshoots the upper bound
    prob.max_position[0] = 1.2;
    prob.velocity[0] = 1.0;
    prob.max_acceleration[0] = 0.3;
    let e = plan(&prob, &o).unwrap_err();
    assert!(
        matches!(e, PlanError::PathOutOfRange { joint: 0, .. }),
        "{e:?}"
    );
    // zero displacement with non-zero target velocity
    let mut p1 = Problem::<1>::rest_to_rest([0.0], [0.0], [1.0], [1.0]);
    p1.target_velocity[0] = 0.1;
    assert_eq!(plan(&p1, &o).unwrap_err().kind(), PlanErrorKind::Illogical);
    // no joints
    let p0 = Problem::<0>::rest_to_rest([], [], [], []);
    assert_eq!(plan(&p0, &o).unwrap_err(), PlanError::NoJoints { joint: 0 });
}

#[test]
fn stay_put_while_moving_brakes_and_returns() {
    let mut prob = Problem::<2>::rest_to_rest([0.0, 0.0], [0.0, 3.0], [1.0; 2], [1.0; 2]);
    prob.velocity[0] = 0.5;
    for sync in [Synchronization::Paper, Synchronization::Exact] {
        let tr = plan(
            &prob,
            &PlanOptions {
                synchronization: sync,
                ..Default::default()
            },
        )
        .unwrap();
        check(tr.profile(0), 0.0, 0.5, 0.0, 0.0, 1.0, 1.0);
        let (lo, hi) = tr.position_extrema()[0];
        assert!(hi >= 0.125 - 1e-12 && lo >= -1e-12, "{lo} {hi}");
        assert_eq!(tr.final_velocity()[0], 0.0);
    }
}

#[test]
fn at_before_and_after() {
    let mut prob = Problem::<1>::rest_to_rest([0.0], [1.0], [2.0], [1.0]);
    prob.target_velocity[0] = 0.5;
    let tr = plan(&prob, &PlanOptions::default()).unwrap();
    let s = tr.at(-1.0)[0];
    assert_eq!((s.position, s.velocity), (0.0, 0.0));
    let t = tr.duration();
    let s = tr.at(t + 2.0)[0];
    assert!((s.position - 2.0).abs() < 1e-12 && s.velocity == 0.5 && s.acceleration == 0.0);
}

#[test]
fn relaxed_start_too_fast_extends() {
    // v0 = 1 with 0.1 to go and a second joint needing 0.5 s: cannot be at 0.1 at 0.5 s
    let mut prob = Problem::<2>::rest_to_rest([0.0; 2], [0.1, 0.0625], [1.0; 2], [1.0; 2]);
    prob.velocity[0] = 1.0;
    prob.target_velocity[0] = 1.0;
    let tr = plan(&prob, &PlanOptions::default()).unwrap();
    assert!(tr.extended());
    let b = tr.blocked_intervals()[0].unwrap();
    assert!((tr.duration() - b.1).abs() < 1e-12);
    check(tr.profile(0), 0.0, 1.0, 0.1, 1.0, 1.0, 1.0);
}

#[test]
fn daring_flags_joints_near_their_limits() {
    // joint 0 sets the time and cruises at its velocity limit: daring; joint 1 moves gently
    let prob = Problem::<2>::rest_to_rest([0.0; 2], [10.0, 0.01], [1.0; 2], [1.0; 2]);
    let tr = plan(&prob, &PlanOptions::default()).unwrap();
    assert_eq!(tr.daring_joints(), [true, false]);
    assert!(tr.daring());
    let tr = plan(
        &prob,
        &PlanOptions {
            daring_fraction: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!tr.daring());
    // full acceleration at low speed is not daring: a short move peaks at 0.3 of vmax
    let short = Problem::<1>::rest_to_rest([0.0], [0.09], [1.0], [1.0]);
    let tr = plan(&short, &PlanOptions::default()).unwrap();
    assert!(!tr.daring(), "peak speed 0.3 of the limit");
    // a start above the velocity limit (a noisy replan) is daring
    let mut fast = Problem::<1>::rest_to_rest([0.0], [5.0], [1.0], [1.0]);
    fast.velocity = [1.2];
    assert!(plan(&fast, &PlanOptions::default()).unwrap().daring());
}

/// Least distance (rad) a joint can cover in `t` from v0 ≥ 0 to w ≥ 0 without reversing.
fn least_forward(v0: f64, w: f64, a: f64, t: f64) -> f64 {
    let vc = (0.5 * (v0 + w - a * t)).max(0.0);
    let t1 = (v0 - vc) / a;
    let t3 = (w - vc) / a;
    0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3) + 0.5 * (vc + w) * t3
}

#[test]
fn relaxation_is_just_enough() {
    // slow-down case and stop-and-wait case
    for &(d, v0, vf, t) in &[
        (0.5, 1.0, 1.0, 0.894),
        (0.5, 1.0, 1.0, 2.5),
        (1.5, 1.5, 1.2, 4.0),
    ] {
        let o = fixed_time_profile_relaxed(0.0, v0, d, vf, 2.0, 1.0, t, Shape::Spread).unwrap();
        assert!(o.relaxed);
        let w = o.final_velocity;
        check(&o.profile, 0.0, v0, d, w, 2.0, 1.0);
        assert!(o.profile.segments().iter().all(|s| s.velocity >= -1e-12));
        assert!(
            (least_forward(v0, w, 1.0, t) - d).abs() < 1e-9,
            "w {w} not at the edge"
        );
        assert!(
            least_forward(v0, w + 1e-6, 1.0, t) > d,
            "a higher final velocity would do"
        );
    }
}

#[test]
fn inputs_beyond_the_scale_are_refused_and_corners_of_it_plan_finitely() {
    // Found by fuzzing: limits of 1e-310 made the minimum time overflow, values of 1e219 made
    // the closed forms' squares overflow. Inputs beyond the scale are refused up front, naming
    // the quantity.
    let mut p = Problem::<2>::rest_to_rest([0.0; 2], [1.0, 1e219], [1.0; 2], [1.0; 2]);
    let err = plan(&p, &PlanOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::OutOfScale {
                joint: 1,
                quantity: "target_position",
                ..
            }
        ),
        "{err}"
    );
    p.target_position[1] = 1.0;
    p.max_acceleration[0] = 1e-310;
    let err = plan(&p, &PlanOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::OutOfScale {
                joint: 0,
                quantity: "max_acceleration",
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(err.kind(), PlanErrorKind::InvalidInput);
    // At the corners of the scale every plan either is refused with a typed error or samples
    // finitely and ends on its target.
    let ends = [1e-100, 1.0, 1e100];
    let mut planned = 0;
    for &d in &[1e-100_f64, 1e100, -1e100] {
        for &vm in &ends {
            for &a in &ends {
                for &v0 in &[0.0, 1e-100, 1e100, -1e100] {
                    for &vf in &[0.0, d.signum() * vm] {
                        for sync in [Synchronization::Paper, Synchronization::Exact] {
                            let mut p = Problem::<1>::rest_to_rest([0.0], [d], [vm], [a]);
                            p.velocity = [v0];
                            p.target_velocity = [vf];
                            let Ok(tr) = plan(
                                &p,
                                &PlanOptions {
                                    synchronization: sync,
                                    ..Default::default()
                                },
                            ) else {
                                continue;
                            };
                            planned += 1;
                            let t_end = tr.duration();
                            assert!(t_end.is_finite(), "{p:?}");
                            for k in 0..=16 {
                                let s = tr.at(t_end * (k as f64 / 16.0))[0];
                                assert!(
                                    s.position.is_finite()
                                        && s.velocity.is_finite()
                                        && s.acceleration.is_finite(),
                                    "{p:?} at {k}/16: {s:?}"
                                );
                            }
                            let (end, _) = integrate(tr.profile(0), 0.0, v0, t_end);
                            // rounding is relative to the positions the joint passes through
                            let (lo, hi) = tr.position_extrema()[0];
                            let scale = d
                                .abs()
                                .max(v0.abs() * t_end)
                                .max(lo.abs())
                                .max(hi.abs())
                                .max(1e-300);
                            // plus what representing instants near the end costs at the speeds used
                            let te = 4.0
                                * f64::EPSILON
                                * t_end
                                * tr.profile(0).peaks().0.max(tr.final_velocity()[0].abs());
                            assert!((end - d).abs() <= 1e-9 * scale + te, "{p:?}: ends at {end}");
                        }
                    }
                }
            }
        }
    }
    assert!(planned > 100, "only {planned} corner problems planned");
    // A plan longer than the longest allowed is refused rather than sampled into infinity.
    let p = Problem::<1>::rest_to_rest([0.0], [1e100], [1e-10], [1.0]);
    let err = plan(&p, &PlanOptions::default()).unwrap_err();
    assert!(
        matches!(err, PlanError::DurationOverflow { joint: 0, .. }),
        "{err}"
    );
    assert_eq!(err.kind(), PlanErrorKind::OutOfReach);
}

#[test]
fn a_distance_lost_against_the_braking_distance_is_an_error_not_a_wrong_plan() {
    // Found by fuzzing: v²/2a ≈ 1e117 rad dwarfs a 5e25 rad displacement; the closed form
    // cannot see the distance and would return an empty plan that never leaves the start.
    let v = 5.142912663207646e25;
    let mut p = Problem::<1>::rest_to_rest([v], [1e-71], [v], [6.7e-67]);
    p.velocity = [v];
    p.target_velocity = [v];
    let options = PlanOptions {
        reject_illogical: false,
        shape: Shape::Trapezoid,
        ..Default::default()
    };
    let err = plan(&p, &options).unwrap_err();
    let PlanError::PrecisionLoss {
        joint: 0,
        quantity,
        value,
        bound,
        allowed,
    } = err
    else {
        panic!("{err}");
    };
    // The message can be read: the two ends print differently, and the miss is more than the
    // margin it names (it once printed the same number twice, without a margin).
    let msg = err.to_string();
    assert_eq!(quantity, "position", "{msg}");
    assert!((value - bound).abs() > allowed && allowed > 0.0, "{msg}");
    assert_ne!(format!("{value:e}"), format!("{bound:e}"), "{msg}");
    for part in [
        format!("position {value:e}"),
        format!("target's {bound:e}"),
        format!("{allowed:e} is allowed"),
    ] {
        assert!(msg.contains(&part), "{msg} lacks {part}");
    }
}
