use super::*;

/// The fit recovers a parabola exactly and a noisy one closely (catches a wrong normal
/// equation or a factor 2 in the acceleration).
#[test]
fn quadratic_fit_recovers_a_parabola() {
    let pts: Vec<(f64, f64)> = (0..50)
        .map(|k| {
            let t = 1.0 + k as f64 * 1e-3;
            (t, 0.3 + 0.2 * t + 0.5 * 3.0 * t * t)
        })
        .collect();
    let f = fit_quadratic(pts.iter().copied()).unwrap();
    assert!(
        (f.acceleration() - 3.0).abs() < 1e-6,
        "{}",
        f.acceleration()
    );
    let t = pts[49].0;
    assert!((f.velocity(t) - (0.2 + 3.0 * t)).abs() < 1e-8);
    assert!((f.position(t) - pts[49].1).abs() < 1e-10);
    // two points: a line
    let f = fit_quadratic([(0.0, 1.0), (1.0, 3.0)].into_iter()).unwrap();
    assert_eq!(f.acceleration(), 0.0);
    assert!((f.velocity(0.5) - 2.0).abs() < 1e-12);
    assert!(fit_quadratic([(0.0, 1.0)].into_iter()).is_none());
}

/// Quantised positions of a joint that accelerates at 2 rad/s² while its plan asks 5, clamped
/// throughout: the estimate is within 1 % of 2 (catches fitting the planned instead of the
/// measured motion, or the coast instead of the phase).
#[test]
fn capability_from_a_quantised_saturated_phase() {
    let mut h = History::new();
    let q = std::f64::consts::TAU / 400_000.0;
    for k in 0..120 {
        let t = k as f64 * 1e-3;
        let p = 0.5 * 2.0 * t * t;
        let p = (p / q).floor() * q;
        h.push(
            t,
            &[p],
            &[JointState {
                position: 2.5 * t * t,
                velocity: 5.0 * t,
                acceleration: 5.0,
            }],
            &[1.0],
        );
    }
    match h.capability(0, 8, f64::NEG_INFINITY, 0.01) {
        Some(Capability::Slope {
            achieved,
            samples,
            saturated,
            ..
        }) => {
            assert!((achieved - 2.0).abs() < 0.02, "{achieved}");
            assert_eq!(samples, 120);
            assert!(saturated);
        }
        other => panic!("{other:?}"),
    }
    // then the plan coasts and the joint keeps 0.2 rad/s: a speed
    let p0 = 0.5 * 2.0 * 0.119 * 0.119;
    for k in 0..40 {
        let t = 0.12 + k as f64 * 1e-3;
        h.push(
            t,
            &[p0 + 0.2 * (t - 0.12)],
            &[JointState {
                position: 0.0,
                velocity: 0.6,
                acceleration: 0.0,
            }],
            &[0.0],
        );
    }
    match h.capability(0, 8, f64::NEG_INFINITY, 0.01) {
        Some(Capability::Speed { achieved, .. }) => {
            assert!((achieved - 0.2).abs() < 1e-6, "{achieved}")
        }
        other => panic!("{other:?}"),
    }
    // a joint whose plan decelerates while it keeps moving at constant speed achieved no slope
    let mut h = History::new();
    for k in 0..50 {
        let t = k as f64 * 1e-3;
        h.push(
            t,
            &[0.3 * t],
            &[JointState {
                position: 0.0,
                velocity: 0.3 - 4.0 * t,
                acceleration: -4.0,
            }],
            &[-1.0],
        );
    }
    match h.capability(0, 8, f64::NEG_INFINITY, 0.01) {
        Some(Capability::Slope { achieved, .. }) => assert!(achieved.abs() < 1e-6),
        other => panic!("{other:?}"),
    }
}

fn limits(vmax: f64, amax: f64) -> Limits {
    Limits {
        vmax,
        amax,
        base_vmax: 2.0,
        base_amax: 10.0,
    }
}

fn two_joints<'a>(
    reference: &'a [JointState; MAX_DOF],
    position: &'a [f64; MAX_DOF],
    clamp: &'a [f64; MAX_DOF],
    alarm: &'a [f64; MAX_DOF],
    history: &'a History,
) -> Watch<'a> {
    Watch {
        n: 2,
        reference,
        position,
        clamp,
        alarm_error: alarm,
        plan_start: 0.0,
        history,
    }
}

/// The response to an alarm: abort under abort-and-hold, a replan up to the bound, the fault
/// at the alarm past it, naming the first joint in alarm and the alarm's number (catches an
/// off-by-one in the bound, or the fault naming joint 0 whatever alarmed).
#[test]
fn an_alarm_is_replanned_up_to_the_bound_then_faults() {
    let o = SupervisorOptions {
        max_replans: 2,
        ..SupervisorOptions::default()
    };
    let mut a = Alarms {
        joints: [false; MAX_DOF],
        early: [false; MAX_DOF],
        predicted: false,
    };
    a.joints[1] = true;
    a.joints[2] = true;
    assert_eq!(o.decide(3, None, 0), Decision::Continue);
    assert_eq!(o.decide(3, Some(a), 0), Decision::Replan(a));
    assert_eq!(o.decide(3, Some(a), 1), Decision::Replan(a));
    assert_eq!(
        o.decide(3, Some(a), 2),
        Decision::TooManyReplans {
            joint: 1,
            alarms: 3
        }
    );
    let abort = SupervisorOptions {
        action: AlarmAction::AbortAndHold,
        ..o
    };
    assert_eq!(abort.decide(3, Some(a), 5), Decision::Abort { joint: 1 });
}

/// The paper's easing against its rule worked by hand: 80 % of a trusted saturated slope,
/// 80 % of the limit in force where the fit is not trusted or the drive had more to give,
/// never above 80 % of the limit in force, the floor refused, the braking need kept, the
/// velocity eased on a coast (catches easing the estimate where it is not trusted, or
/// easing past the floor).
#[test]
fn the_paper_easing_follows_its_rule() {
    let o = SupervisorOptions::default();
    let trusted = Capability::Slope {
        achieved: 4.0,
        error: 0.1,
        samples: 20,
        saturated: true,
    };
    let e = o.ease_paper(Some(trusted), limits(1.0, 8.0), None).unwrap();
    assert!(
        (e.amax - 3.2).abs() < 1e-12 && e.estimate_used && e.drive_saturated && e.vmax == 1.0,
        "{e:?}"
    );
    // a noisy fit (standard error past a tenth) eases the limit in force
    let noisy = Capability::Slope {
        achieved: 4.0,
        error: 0.5,
        samples: 20,
        saturated: true,
    };
    let e = o.ease_paper(Some(noisy), limits(1.0, 8.0), None).unwrap();
    assert!((e.amax - 6.4).abs() < 1e-12 && !e.estimate_used, "{e:?}");
    // an estimate above the limit in force does not raise it
    let high = Capability::Slope {
        achieved: 20.0,
        error: 0.1,
        samples: 20,
        saturated: true,
    };
    assert!(
        (o.ease_paper(Some(high), limits(1.0, 8.0), None)
            .unwrap()
            .amax
            - 6.4)
            .abs()
            < 1e-12
    );
    // never below the floor (2 % of the move's 10 rad/s²), and at the floor a fault
    let tiny = Capability::Slope {
        achieved: 1e-3,
        error: 1e-5,
        samples: 20,
        saturated: true,
    };
    assert!(
        (o.ease_paper(Some(tiny), limits(1.0, 8.0), None)
            .unwrap()
            .amax
            - 0.2)
            .abs()
            < 1e-12
    );
    assert_eq!(o.ease_paper(Some(tiny), limits(1.0, 0.2), None), Err(0.2));
    // the braking need wins over the easing, but never passes the limit in force
    assert!(
        (o.ease_paper(Some(trusted), limits(1.0, 8.0), Some(5.0))
            .unwrap()
            .amax
            - 5.0)
            .abs()
            < 1e-12
    );
    assert!(
        (o.ease_paper(Some(trusted), limits(1.0, 8.0), Some(50.0))
            .unwrap()
            .amax
            - 8.0)
            .abs()
            < 1e-12
    );
    // a coast eases the velocity limit to 80 % of the speed kept
    let e = o
        .ease_paper(
            Some(Capability::Speed {
                achieved: 0.5,
                samples: 30,
            }),
            limits(1.0, 8.0),
            None,
        )
        .unwrap();
    assert!(
        (e.vmax - 0.4).abs() < 1e-12 && e.amax == 8.0 && e.estimate == Estimate::Speed(0.5),
        "{e:?}"
    );
}

/// The time-scaling's easing: velocity ÷ k, acceleration ÷ k², k capped at MAX_SCALE, the
/// floors and the braking need (catches ÷ k on the acceleration, or no cap).
#[test]
fn the_scaled_easing_divides_by_k_and_k_squared() {
    let o = SupervisorOptions::default();
    let (v, a) = o.ease_scaled(2.0, limits(1.0, 8.0), None).unwrap();
    assert!(
        (v - 0.5).abs() < 1e-12 && (a - 2.0).abs() < 1e-12,
        "{v} {a}"
    );
    let (v, a) = o.ease_scaled(100.0, limits(1.0, 8.0), None).unwrap();
    assert!(
        (v - 1.0 / MAX_SCALE).abs() < 1e-12 && (a - 8.0 / (MAX_SCALE * MAX_SCALE)).abs() < 1e-12
    );
    let (_, a) = o.ease_scaled(2.0, limits(1.0, 8.0), Some(3.0)).unwrap();
    assert!((a - 3.0).abs() < 1e-12);
    assert_eq!(o.ease_scaled(2.0, limits(1.0, 0.2), None), Err(0.2));
}

/// A saturated run survives gaps of up to SATURATION_GAP ticks and ends after a longer one;
/// a clamp away from the error does not count (catches a run reset by every noisy tick).
#[test]
fn saturation_runs_bridge_short_gaps() {
    let mut r = SaturationRuns::default();
    for _ in 0..10 {
        r.tick(0, 1.0, 0.01);
    }
    for _ in 0..SATURATION_GAP {
        r.tick(0, 0.0, 0.01);
    }
    r.tick(0, 1.0, 0.01);
    assert_eq!(r.ticks(0), 11);
    r.tick(0, -1.0, 0.01);
    assert_eq!(r.ticks(0), 11);
    for _ in 0..SATURATION_GAP {
        r.tick(0, 0.0, 0.01);
    }
    assert_eq!(r.ticks(0), 0);
}

/// The alarms on the joints' state: the paper's at the error limit; the feasibility
/// supervisor's not for lag within ten limits while the drive has margin, but for a
/// saturated drive past the limit, or past ten limits whatever (catches the feasibility
/// supervisor alarming on lag, the paper's missing it).
#[test]
fn the_alarms_on_the_joints_state() {
    let h = History::new();
    let mut reference = [JointState::default(); MAX_DOF];
    reference[0].position = 0.02;
    reference[1].position = 0.005;
    let position = [0.0; MAX_DOF];
    let alarm = [0.01; MAX_DOF];
    let free = [0.0; MAX_DOF];
    let w = two_joints(&reference, &position, &free, &alarm, &h);
    let o = SupervisorOptions::default();
    let a = o
        .detect_paper(&w, 0, &mut SaturationRuns::default())
        .unwrap();
    assert!(a.joints[0] && !a.joints[1] && !a.early[0] && !a.predicted);
    // feasibility: 2 limits of lag with a free drive is no alarm
    assert_eq!(
        o.detect_saturated(&w, 5, &mut SaturationRuns::default()),
        None
    );
    // … the drive clamped towards the error for 5 ticks is
    let clamped = [1.0; MAX_DOF];
    let w = two_joints(&reference, &position, &clamped, &alarm, &h);
    let mut runs = SaturationRuns::default();
    for _ in 0..4 {
        assert_eq!(o.detect_saturated(&w, 5, &mut runs), None);
    }
    let a = o.detect_saturated(&w, 5, &mut runs).unwrap();
    assert!(a.joints[0] && !a.joints[1], "{a:?}");
    // … and past LOST_TRACK limits, at once
    reference[1].position = 0.11;
    let w = two_joints(&reference, &position, &free, &alarm, &h);
    let a = o
        .detect_saturated(&w, 5, &mut SaturationRuns::default())
        .unwrap();
    assert!(!a.joints[0] && a.joints[1]);
    // the prediction's alarm: the joints whose plan needs slowing
    let mut need = [1.0; MAX_DOF];
    assert_eq!(SupervisorOptions::detect_predicted(2, &need), None);
    need[1] = 1.3;
    let a = SupervisorOptions::detect_predicted(2, &need).unwrap();
    assert!(a.predicted && a.joints[1] && !a.joints[0]);
}
