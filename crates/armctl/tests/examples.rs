//! Every example runs, writes its figure, and shows what it claims: each example's `run` is
//! called here (the example files are included as modules) and its report checked against an
//! independent computation or an invariant. Each check names the wrong code it catches.

use armctl::arm::kinematics::{flange_pose, link_poses};
use armctl::arm::{dynamics, ArmModel};
use armctl::nalgebra::Isometry3;
use armctl::plan::{PlanError, PlanErrorKind, Profile};
use std::path::{Path, PathBuf};

#[path = "../examples/01_plan_one_joint.rs"]
mod ex01;
#[path = "../examples/02_synchronise_six.rs"]
mod ex02;
#[path = "../examples/03_chain_calls.rs"]
mod ex03;
#[path = "../examples/04_illegal_illogical_daring.rs"]
mod ex04;
#[path = "../examples/05_cartesian_move.rs"]
mod ex05;
#[path = "../examples/06_closed_loop.rs"]
mod ex06;
#[path = "../examples/07_water_tank.rs"]
mod ex07;
#[path = "../examples/08_mjcf.rs"]
mod ex08;
#[path = "../examples/09_urdf.rs"]
mod ex09;
#[path = "../examples/10_dynamics.rs"]
mod ex10;
#[path = "../examples/11_brake_release.rs"]
mod ex11;

fn out(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("examples")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The figure is a PNG with something drawn in it: a blank 800 × 500 PNG compresses to ~2 kB,
/// so an example that wrote an empty canvas (or no file, or another format) fails here.
fn check_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert!(
        bytes.len() > 10_000,
        "{}: {} bytes, nothing drawn",
        path.display(),
        bytes.len()
    );
}

/// A profile's end state integrated from its segments here, not with `Profile::at`: each segment
/// must start where the one before ends (position and velocity), and the last runs to `duration`.
fn integrate(p: &Profile, duration: f64) -> (f64, f64) {
    let s = p.segments();
    for w in s.windows(2) {
        let dt = w[1].start_time - w[0].start_time;
        let q = w[0].position + w[0].velocity * dt + 0.5 * w[0].acceleration * dt * dt;
        let v = w[0].velocity + w[0].acceleration * dt;
        assert!(
            (q - w[1].position).abs() < 1e-9 && (v - w[1].velocity).abs() < 1e-9,
            "segments do not join: {w:?}"
        );
    }
    let l = s.last().unwrap();
    let dt = duration - l.start_time;
    (
        l.position + l.velocity * dt + 0.5 * l.acceleration * dt * dt,
        l.velocity + l.acceleration * dt,
    )
}

/// Rest-to-rest minimum time of a distance `d` under `v`, `a`: a trapezoid or a triangle.
fn min_time(d: f64, v: f64, a: f64) -> f64 {
    let d = d.abs();
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

fn same_pose(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() < tol
        && a.rotation.angle_to(&b.rotation) < tol
}

#[test]
fn ex01_plan_one_joint() {
    let r = ex01::run(&out("01")).unwrap();
    let p = ex01::problem();
    // catches a planner slower or faster than minimum time: 1 rad at 1 rad/s, 2 rad/s² is a
    // trapezoid, 0.5 s up, 0.5 s cruising, 0.5 s down
    assert!(
        (r.trajectory.duration() - 1.5).abs() < 1e-9,
        "{}",
        r.trajectory.duration()
    );
    assert!((min_time(1.0, 1.0, 2.0) - 1.5).abs() < 1e-12);
    // catches segments that do not add up to the target, or that break the limits
    let (q, v) = integrate(r.trajectory.profile(0), r.trajectory.duration());
    assert!(
        (q - p.target_position[0]).abs() < 1e-9 && v.abs() < 1e-9,
        "ends at {q} rad, {v} rad/s"
    );
    for s in r.trajectory.profile(0).segments() {
        assert!(
            s.acceleration.abs() <= p.max_acceleration[0] + 1e-12
                && s.velocity.abs() <= p.max_velocity[0] + 1e-12,
            "{s:?}"
        );
    }
    check_png(&r.figure);
}

#[test]
fn ex02_synchronise_six() {
    let r = ex02::run(&out("02")).unwrap();
    let p = ex02::problem();
    let tr = &r.trajectory;
    // catches a wrong minimum time per joint (checked against the closed form here)
    let mins: Vec<f64> = (0..6)
        .map(|j| {
            min_time(
                p.target_position[j] - p.position[j],
                p.max_velocity[j],
                p.max_acceleration[j],
            )
        })
        .collect();
    for j in 0..6 {
        assert!(
            (tr.min_durations()[j] - mins[j]).abs() < 1e-9,
            "joint {j}: {} vs {}",
            tr.min_durations()[j],
            mins[j]
        );
    }
    // catches synchronising to anything but the slowest joint
    let slowest = mins.iter().cloned().fold(0.0, f64::max);
    assert!(
        (tr.duration() - slowest).abs() < 1e-9,
        "{} vs {slowest}",
        tr.duration()
    );
    // catches a joint that arrives early (not stretched) or not at all
    for j in 0..6 {
        let (q, v) = integrate(tr.profile(j), tr.duration());
        assert!(
            (q - p.target_position[j]).abs() < 1e-9 && v.abs() < 1e-9,
            "joint {j} ends at {q}, {v}"
        );
        let before = tr.at(tr.duration() - 0.02)[j];
        assert!(
            before.velocity.abs() > 1e-6,
            "joint {j} is already still 20 ms before the end"
        );
    }
    check_png(&r.figure);
}

#[test]
fn ex03_chain_calls() {
    let r = ex03::run(&out("03")).unwrap();
    let p = ex03::first_problem();
    // catches a first call that misses its target or its final velocities (where not relaxed)
    for j in 0..3 {
        let (q, v) = integrate(r.first.profile(j), r.first.duration());
        assert!(
            (q - p.target_position[j]).abs() < 1e-9,
            "joint {j} ends at {q}"
        );
        if !r.first.relaxed()[j] {
            assert!(
                (v - p.target_velocity[j]).abs() < 1e-9,
                "joint {j} ends at {v} rad/s"
            );
        }
        // catches a second call that does not start from the first's end state
        let end = r.first.at(r.first.duration())[j];
        let start = r.second.at(0.0)[j];
        assert!(
            (end.position - start.position).abs() < 1e-9
                && (end.velocity - start.velocity).abs() < 1e-9,
            "joint {j}: {end:?} → {start:?}"
        );
        let (q2, v2) = integrate(r.second.profile(j), r.second.duration());
        assert!(
            (q2 - ex03::SECOND_TARGET[j]).abs() < 1e-9 && v2.abs() < 1e-9,
            "joint {j} ends the chain at {q2}, {v2}"
        );
    }
    // the example is about final velocities: at least one joint really passes through moving
    assert!(
        r.first.final_velocity().iter().any(|v| v.abs() > 0.1),
        "{:?}",
        r.first.final_velocity()
    );
    check_png(&r.figure);
}

#[test]
fn ex04_illegal_illogical_daring() {
    let r = ex04::run(&out("04")).unwrap();
    // catches an illegal call taken for another class of error, or blamed on the wrong joint
    assert_eq!(r.illegal.kind(), PlanErrorKind::OutOfReach, "{}", r.illegal);
    assert_eq!(r.illegal.joint(), Some(0));
    // catches an illogical call not recognised as such
    assert!(
        matches!(r.illogical, PlanError::Illogical { joint: 1, .. }),
        "{}",
        r.illogical
    );
    assert_eq!(r.illogical.kind(), PlanErrorKind::Illogical);
    // allowed, the illogical call overshoots 0.5 rad and comes back with −0.3 rad/s
    let (_, hi) = r.overshoot.profile(1).position_extrema();
    assert!(hi > 0.5 + 1e-3, "no overshoot: peak {hi}");
    let (q, v) = integrate(r.overshoot.profile(1), r.overshoot.duration());
    assert!(
        (q - 0.5).abs() < 1e-9 && (v + 0.3).abs() < 1e-9,
        "ends at {q}, {v}"
    );
    // catches a wrong daring flag: joint 0's sampled peak speed is above 80 % of 1 rad/s, joint 1's is not
    let peak = |j: usize| {
        (0..=1000)
            .map(|k| {
                r.daring.at(r.daring.duration() * k as f64 / 1000.0)[j]
                    .velocity
                    .abs()
            })
            .fold(0.0, f64::max)
    };
    assert!(
        peak(0) > 0.8 && peak(1) <= 0.8,
        "peaks {} {}",
        peak(0),
        peak(1)
    );
    assert_eq!(r.daring.daring_joints(), [true, false]);
    check_png(&r.figure);
}

#[test]
fn ex05_cartesian_move() {
    let r = ex05::run(&out("05")).unwrap();
    let arm = ArmModel::puma560();
    // catches an IK solution that does not reach the asked pose
    assert!(r.solutions.len() >= 2, "{} solutions", r.solutions.len());
    for q in &r.solutions {
        assert!(
            same_pose(&flange_pose(&arm, q).unwrap(), &r.target, 1e-9),
            "{q:?}"
        );
    }
    // catches the controller taking another solution than the one nearest the start
    let dist = |q: &[f64; 6]| {
        q.iter()
            .zip(ex05::START)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
    };
    let nearest = r
        .solutions
        .iter()
        .min_by(|a, b| dist(a).total_cmp(&dist(b)))
        .unwrap();
    assert!(
        nearest
            .iter()
            .zip(r.chosen)
            .all(|(a, b)| (a - b).abs() < 1e-9),
        "{nearest:?} vs {:?}",
        r.chosen
    );
    // catches a closed loop that does not get there: the flange within 1 mm of the asked point
    let reached = flange_pose(&arm, &r.final_q).unwrap();
    let e = (reached.translation.vector - r.target.translation.vector).norm();
    assert!(e < 1e-3, "flange {e} m from the target");
    check_png(&r.figure);
}

#[test]
fn ex06_closed_loop() {
    let r = ex06::run(&out("06")).unwrap();
    // catches a supervisor that never notices the payload (no alarm, no replan)
    assert!(
        r.holding && r.alarms >= 1 && r.replans >= 1,
        "holding {} alarms {} replans {}",
        r.holding,
        r.alarms,
        r.replans
    );
    // catches a loop that stops short: every drive shaft (what the controller senses; the links
    // differ by the backlash) within 1 mrad of its target
    let worst = (0..6)
        .map(|j| (r.final_q[j] - r.target[j]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "final error {worst} rad");
    // catches joints that no longer arrive together after the replan
    assert_eq!(r.arrivals.len(), 3, "{:?}", r.arrivals);
    let spread = r.arrivals.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - r.arrivals.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread < 5e-3, "arrivals {:?}", r.arrivals);
    check_png(&r.figure);
}

#[test]
fn ex07_water_tank() {
    let r = ex07::run(&out("07")).unwrap();
    // catches a medium that does nothing (or is not applied): the water makes the move later
    assert!(
        r.water.done > r.air.done + 0.01,
        "air {} s, water {} s",
        r.air.done,
        r.water.done
    );
    // the load alone does not need a replan; the load in water does
    assert!(
        r.air.replans == 0 && r.water.replans >= 1,
        "replans: air {} water {}",
        r.air.replans,
        r.water.replans
    );
    // and the controller still gets there in both (drive shafts within 1 mrad)
    assert!(
        r.air.final_error < 1e-3 && r.water.final_error < 1e-3,
        "{} {}",
        r.air.final_error,
        r.water.final_error
    );
    check_png(&r.figure);
}

#[test]
fn ex08_mjcf() {
    let r = ex08::run(&out("08")).unwrap();
    // catches a model file not written, or not the XML shown
    assert_eq!(std::fs::read_to_string(&r.model_file).unwrap(), r.xml);
    // catches a joint or motor lost, or the payload left out
    assert!(r.xml.starts_with("<mujoco model=\"vicarm\">"));
    assert_eq!(r.xml.matches("<joint ").count(), 6);
    assert_eq!(r.xml.matches("<motor ").count(), 6);
    let payload = &r.xml[r
        .xml
        .find("<body name=\"payload\"")
        .expect("no payload body")..];
    assert!(
        payload.contains(&format!("mass=\"{}\"", ex08::PAYLOAD_KG)),
        "{}",
        &payload[..payload.len().min(300)]
    );
    check_png(&r.figure);
}

#[test]
fn ex09_urdf() {
    let r = ex09::run(&out("09"), &ex09::default_urdf()).unwrap();
    // catches a chain misread from the URDF (fixed joints counted, or joints lost)
    assert_eq!(r.arm.dof(), 6);
    let names: Vec<&str> = r.frames.iter().map(|(n, _)| n.as_str()).collect();
    for link in [
        "base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
        "tool0",
    ] {
        assert!(names.contains(&link), "{link} missing from {names:?}");
    }
    // catches frame_pose disagreeing with the chain: each frame is its joint's moving frame
    // (from link_poses) times its fixed placement
    let mut links = [Isometry3::identity(); 6];
    link_poses(&r.arm, &ex09::Q, &mut links).unwrap();
    for f in r.arm.frames() {
        let expect = f.joint.map_or(Isometry3::identity(), |j| links[j]) * f.placement;
        let got = &r.frames.iter().find(|(n, _)| *n == f.name).unwrap().1;
        assert!(same_pose(got, &expect, 1e-12), "{}", f.name);
    }
    assert_eq!(r.arm.frame("tool0").unwrap().joint, Some(5));
    check_png(&r.figure);
}

#[test]
fn ex10_dynamics() {
    let r = ex10::run(&out("10")).unwrap();
    assert_eq!(r.cases.len(), 4);
    for c in &r.cases {
        let mut arm = ArmModel::puma560();
        arm.set_payload(ex10::payload(c.load)).unwrap();
        // catches gravity torques that are not inverse dynamics at rest with no acceleration
        let mut tau = [0.0; 6];
        dynamics::inverse_dynamics(&arm, &c.q, &[0.0; 6], &[0.0; 6], &mut tau).unwrap();
        for j in 0..6 {
            assert!(
                (tau[j] - c.gravity[j]).abs() < 1e-9,
                "joint {j}: {} vs {}",
                tau[j],
                c.gravity[j]
            );
        }
        // catches a falling acceleration that does not solve M q̈ + g = 0 (τ = 0, q̇ = 0)
        for i in 0..6 {
            let mq: f64 = (0..6)
                .map(|k| c.mass_matrix[i * 6 + k] * c.falling[k])
                .sum();
            assert!(
                (mq + c.gravity[i]).abs() < 1e-8,
                "row {i}: {mq} vs {}",
                -c.gravity[i]
            );
            assert!(c.mass_matrix[i * 6 + i] > 0.0);
            for k in 0..6 {
                assert!((c.mass_matrix[i * 6 + k] - c.mass_matrix[k * 6 + i]).abs() < 1e-12);
            }
        }
    }
    // catches a payload that changes nothing: stretched, the shoulder holds more with 2.5 kg
    assert!(
        r.cases[2].gravity[1].abs() > r.cases[0].gravity[1].abs() + 0.1,
        "{} vs {}",
        r.cases[2].gravity[1],
        r.cases[0].gravity[1]
    );
    check_png(&r.figure);
}

#[test]
fn ex11_brake_release() {
    let r = ex11::run(&out("11")).unwrap();
    // catches brakes that do not release (no fall) or a servo that never catches the arm
    assert!(r.fell > 1e-3, "fell {} rad", r.fell);
    assert!(
        r.final_speed.abs() < 1e-2,
        "still moving at {} rad/s",
        r.final_speed
    );
    let lowest = r.q1.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!((r.q1[0].1 - lowest - r.fell).abs() < 1e-12);
    check_png(&r.figure);
}
