//! Jacobian against finite differences of FK, and inverse kinematics round trips.

use armctl::arm::ik::{self, DlsOptions};
use armctl::arm::{
    flange_pose, jacobian, ArmModel, Elbow, IkError, JointKind, Shoulder, SphericalWristIk, Wrist,
};
use armctl::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use std::f64::consts::{FRAC_PI_2, PI};

fn models() -> Vec<ArmModel> {
    vec![
        ArmModel::puma560(),
        ArmModel::puma560_modified(),
        ArmModel::stanford(),
        ArmModel::vicarm(),
    ]
}

fn random_q(m: &ArmModel, rng: &mut impl RngExt) -> Vec<f64> {
    m.joints()
        .iter()
        .map(|j| {
            let lo = j.min_position.max(-PI);
            let hi = j.max_position.min(PI);
            rng.random_range(lo..hi)
        })
        .collect()
}

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

#[test]
fn jacobian_matches_finite_differences_on_every_model() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for m in models() {
        for _ in 0..20 {
            let q = random_q(&m, &mut rng);
            let j = jacobian(&m, &q).unwrap();
            let h = 1e-6;
            for i in 0..m.dof() {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[i] += h;
                qm[i] -= h;
                let tp = flange_pose(&m, &qp).unwrap();
                let tm = flange_pose(&m, &qm).unwrap();
                let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                for k in 0..3 {
                    assert!(
                        (j[(k, i)] - v[k]).abs() < 1e-7,
                        "{} joint {i} linear {k}: {} vs {}",
                        m.name,
                        j[(k, i)],
                        v[k]
                    );
                    assert!(
                        (j[(k + 3, i)] - w[k]).abs() < 1e-7,
                        "{} joint {i} angular {k}: {} vs {}",
                        m.name,
                        j[(k + 3, i)],
                        w[k]
                    );
                }
                if m.joints()[i].kind == JointKind::Prismatic {
                    assert!(w.norm() < 1e-9);
                }
            }
        }
    }
}

/// Every solution round-trips, and one of them is the posture the pose came from.
fn check_round_trip(m: &ArmModel, q: &[f64]) -> usize {
    let target = flange_pose(m, q).unwrap();
    let sols = ik::closed_form(m, &target, Some(q))
        .unwrap_or_else(|e| panic!("{}: {e} for q = {q:?}", m.name));
    for s in sols.iter() {
        assert!(s.q.iter().all(|v| v.is_finite()));
        let (dp, dr) = pose_error(&flange_pose(m, &s.q).unwrap(), &target);
        assert!(
            dp < 1e-10 && dr < 1e-10,
            "{} {}: errors {dp:e} m, {dr:e} rad, q = {:?} from {q:?}",
            m.name,
            s,
            s.q
        );
        for (v, j) in s.q.iter().zip(m.joints()) {
            assert!(*v >= j.min_position && *v <= j.max_position);
        }
    }
    // Sorted nearest first, and the nearest is the original posture.
    let d: f64 = sols.as_slice()[0]
        .q
        .iter()
        .zip(q)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        d < 1e-6,
        "{}: nearest solution {:?} is {d} from {q:?}",
        m.name,
        sols.as_slice()[0].q
    );
    sols.len()
}

#[test]
fn closed_form_round_trips_on_random_postures() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for m in [
        ArmModel::puma560(),
        ArmModel::vicarm(),
        ArmModel::puma560_modified(),
    ] {
        let mut eight = 0;
        for _ in 0..2000 {
            let q = random_q(&m, &mut rng);
            if check_round_trip(&m, &q) == 8 {
                eight += 1;
            }
        }
        // The ranges cut some solutions, but generic postures usually have all eight.
        assert!(
            eight > 100,
            "{}: only {eight} postures had 8 solutions",
            m.name
        );
    }
}

#[test]
fn the_eight_puma_solutions_have_eight_labels() {
    // The PUMA's ranges cut the back-reaching solutions; open them to see all eight.
    let mut m = ArmModel::puma560();
    for i in 0..6 {
        m.set_joint_range(i, -2.0 * PI, 2.0 * PI).unwrap();
    }
    let q = [0.3, 0.6, -1.2, 0.4, 0.7, -0.5];
    let target = flange_pose(&m, &q).unwrap();
    let sols = ik::closed_form(&m, &target, None).unwrap();
    assert_eq!(sols.len(), 8);
    let mut labels: Vec<String> = sols.iter().map(|s| s.config.unwrap().to_string()).collect();
    labels.sort();
    labels.dedup();
    assert_eq!(labels.len(), 8, "{labels:?}");
    // The original posture: wrist centre ahead of the shoulder, q5 > 0.
    let own = sols.nearest(&q).unwrap();
    let own_config = own.config.unwrap();
    assert_eq!(own_config.shoulder, Shoulder::Right);
    assert_eq!(own_config.wrist, Wrist::NotFlipped);
    // Flipping the wrist: q4 + π, −q5, q6 + π, same arm.
    let flip = sols
        .with_config(armctl::arm::Configuration {
            wrist: Wrist::Flipped,
            ..own_config
        })
        .unwrap();
    assert!((flip.q[4] + q[4]).abs() < 1e-9);
    assert!(((flip.q[3] - q[3]).abs() - PI).abs() < 1e-9);
    // Elbow down keeps joint 1.
    let down = sols
        .with_config(armctl::arm::Configuration {
            elbow: if own_config.elbow == Elbow::Up {
                Elbow::Down
            } else {
                Elbow::Up
            },
            ..own_config
        })
        .unwrap();
    assert!((down.q[0] - q[0]).abs() < 1e-9);
}

#[test]
fn near_singular_postures_give_finite_round_tripping_solutions() {
    let cases: Vec<(ArmModel, [f64; 6])> = vec![
        // Wrist aligned (q5 = 0): only q4 + q6 is fixed.
        (ArmModel::puma560(), [0.2, 0.5, -0.8, 0.7, 0.0, 0.3]),
        (ArmModel::vicarm(), [0.2, 0.5, -0.8, 0.7, 0.0, 0.3]),
        // Arm stretched (PUMA: q3 = −π/2 puts forearm and upper arm in line).
        (
            ArmModel::puma560(),
            [
                0.1,
                0.4,
                -FRAC_PI_2 + (0.0203f64).atan2(0.4318),
                0.2,
                0.5,
                0.1,
            ],
        ),
        (ArmModel::vicarm(), [0.1, 0.4, -FRAC_PI_2, 0.2, 0.5, 0.1]),
        // Shoulder singularity: VICARM straight up, wrist centre on axis 1.
        (
            ArmModel::vicarm(),
            [0.4, FRAC_PI_2, -FRAC_PI_2, 0.3, 0.6, 0.2],
        ),
        // All at once.
        (
            ArmModel::vicarm(),
            [0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0],
        ),
        (ArmModel::puma560(), [0.0; 6]),
    ];
    for (m, q) in cases {
        let target = flange_pose(&m, &q).unwrap();
        for near in [None, Some(&q[..])] {
            let sols = ik::closed_form(&m, &target, near)
                .unwrap_or_else(|e| panic!("{} {q:?}: {e}", m.name));
            assert!(!sols.is_empty());
            for s in sols.iter() {
                let (dp, dr) = pose_error(&flange_pose(&m, &s.q).unwrap(), &target);
                assert!(
                    dp < 1e-9 && dr < 1e-9,
                    "{} {q:?} {}: {dp:e} {dr:e} {:?}",
                    m.name,
                    s,
                    s.q
                );
            }
            if near.is_some() {
                // With the free angle kept at its current value, the nearest solution is q itself.
                let d: f64 = sols.as_slice()[0]
                    .q
                    .iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(
                    d < 1e-6,
                    "{} {q:?}: nearest {:?}",
                    m.name,
                    sols.as_slice()[0].q
                );
            }
        }
    }
}

#[test]
fn out_of_reach_says_how_far() {
    let m = ArmModel::vicarm();
    // Wrist centre 1 m above the shoulder: the reach is 0.6096 m, so 0.3904 m out.
    let wrist = Vector3::new(0.0, 0.0, 0.3 + 1.0);
    let target = Isometry3::from_parts(
        Translation3::from(wrist + Vector3::new(0.0, 0.0, 0.0508)),
        UnitQuaternion::identity(),
    );
    match ik::closed_form(&m, &target, None) {
        Err(IkError::Unreachable { distance, .. }) => {
            assert!((distance - 0.3904).abs() < 1e-9, "{distance}")
        }
        other => panic!("{other:?}"),
    }
    // PUMA: wrist centre on axis 1, inside the 0.15005 m shoulder-offset cylinder.
    let p = ArmModel::puma560();
    let target =
        Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.2), UnitQuaternion::identity());
    match ik::closed_form(&p, &target, None) {
        Err(IkError::Unreachable { distance, .. }) => {
            assert!((distance - 0.15005).abs() < 1e-6, "{distance}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn closed_form_refuses_arms_it_does_not_fit_and_bad_arguments() {
    assert!(matches!(
        SphericalWristIk::new(&ArmModel::stanford()),
        Err(IkError::NotApplicable(_))
    ));
    let m = ArmModel::puma560();
    let t = flange_pose(&m, &[0.0; 6]).unwrap();
    assert!(matches!(
        ik::closed_form(&m, &t, Some(&[0.0; 5])),
        Err(IkError::Argument(_))
    ));
    let bad = Isometry3::from_parts(
        Translation3::new(f64::NAN, 0.0, 0.0),
        UnitQuaternion::identity(),
    );
    assert!(matches!(
        ik::closed_form(&m, &bad, None),
        Err(IkError::NonFiniteTarget)
    ));
}

#[test]
fn solutions_outside_the_ranges_are_dropped() {
    let mut m = ArmModel::vicarm();
    let q = [0.3, 0.6, -1.2, 0.4, 0.7, -0.5];
    let t = flange_pose(&m, &q).unwrap();
    let all = ik::closed_form(&m, &t, None).unwrap().len();
    let hi = m.joints()[4].max_position;
    m.set_joint_range(4, 0.0, hi).unwrap(); // only q5 ≥ 0: no flipped wrists
    let sols = ik::closed_form(&m, &t, None).unwrap();
    assert_eq!(sols.len() * 2, all);
    assert!(sols
        .iter()
        .all(|s| s.config.unwrap().wrist == Wrist::NotFlipped));
    m.set_joint_range(0, 2.0, 2.1).unwrap(); // joint 1 between 2 and 2.1 rad
    assert!(matches!(
        ik::closed_form(&m, &t, None),
        Err(IkError::OutOfRange { joint: 0, .. })
    ));
    // The error names the joint as the model does, not by its number.
    let mut joints = m.joints().to_vec();
    joints[0].name = "waist".into();
    let named = ArmModel::new("named", joints, *m.flange(), m.gravity()).unwrap();
    match ik::closed_form(&named, &t, None) {
        Err(e @ IkError::OutOfRange { joint: 0, .. }) => {
            assert_eq!(
                e,
                IkError::OutOfRange {
                    joint: 0,
                    name: "waist".into()
                }
            );
            assert!(e.to_string().contains("joint 0 (waist)"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn solve_takes_the_closed_form_where_it_applies_and_dls_elsewhere() {
    // PUMA-class arms: exactly the closed form's answer, every solution labelled.
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for m in [ArmModel::puma560(), ArmModel::vicarm()] {
        for _ in 0..50 {
            let q = random_q(&m, &mut rng);
            let t = flange_pose(&m, &q).unwrap();
            let sols = ik::solve(&m, &t, Some(&q)).unwrap();
            assert_eq!(sols, ik::closed_form(&m, &t, Some(&q)).unwrap());
            assert!(sols.iter().all(|s| s.config.is_some()));
        }
    }
    // The Stanford arm (a prismatic joint): one unlabelled DLS solution, from `near`, in range.
    let m = ArmModel::stanford();
    assert!(SphericalWristIk::new(&m).is_err());
    for _ in 0..50 {
        let q = random_q(&m, &mut rng);
        let t = flange_pose(&m, &q).unwrap();
        let near: Vec<f64> = q
            .iter()
            .zip(m.joints())
            .map(|(v, j)| (v + 0.05).clamp(j.min_position, j.max_position))
            .collect();
        let sols = ik::solve(&m, &t, Some(&near)).unwrap();
        assert_eq!(sols.len(), 1);
        let s = &sols.as_slice()[0];
        assert_eq!(
            (s.config, s.to_string().as_str(), s.q.dof()),
            (None, "dls", 6)
        );
        let (dp, dr) = pose_error(&flange_pose(&m, &s.q).unwrap(), &t);
        assert!(dp < 1e-10 && dr < 1e-10, "{dp:e} {dr:e}");
        assert!(s
            .q
            .iter()
            .zip(m.joints())
            .all(|(v, j)| *v >= j.min_position && *v <= j.max_position));
        // The same as DLS itself from the same start.
        let mut out = [0.0; 6];
        ik::dls(&m, &t, &near, &DlsOptions::default(), &mut out).unwrap();
        assert_eq!(&s.q[..], &out[..]);
    }
    // Without `near` it starts at mid-range: a pose of the mid-range posture is found at once.
    let mid: Vec<f64> = m
        .joints()
        .iter()
        .map(|j| 0.5 * (j.min_position + j.max_position))
        .collect();
    let t = flange_pose(&m, &mid).unwrap();
    let s = ik::solve(&m, &t, None).unwrap().as_slice()[0];
    assert!(
        s.q.iter().zip(&mid).all(|(a, b)| (a - b).abs() < 1e-12),
        "{:?} vs {mid:?}",
        s.q
    );
    // Bad arguments are typed errors on both routes; so is a pose DLS cannot reach.
    assert!(matches!(
        ik::solve(&m, &t, Some(&[0.0; 5])),
        Err(IkError::Argument(_))
    ));
    assert!(matches!(
        ik::solve(&ArmModel::puma560(), &t, Some(&[0.0; 5])),
        Err(IkError::Argument(_))
    ));
    let far = Isometry3::from_parts(Translation3::new(5.0, 0.0, 0.0), UnitQuaternion::identity());
    assert!(matches!(
        ik::solve(&m, &far, None),
        Err(IkError::NotConverged { .. })
    ));
}

#[test]
fn wrap_around_picks_the_turn_nearest_the_reference() {
    // PUMA joint 6 spans ±266°: q6 = 4 rad is inside; IK near it must give 4, not 4 − 2π.
    let m = ArmModel::puma560();
    let q = [0.3, 0.6, -1.2, 0.4, 0.7, 4.0];
    let t = flange_pose(&m, &q).unwrap();
    let sols = ik::closed_form(&m, &t, Some(&q)).unwrap();
    assert!((sols.as_slice()[0].q[5] - 4.0).abs() < 1e-9);
    let sols = ik::closed_form(&m, &t, None).unwrap();
    let own = sols
        .iter()
        .find(|s| (s.q[0] - 0.3).abs() < 1e-9 && (s.q[4] - 0.7).abs() < 1e-9)
        .unwrap();
    assert!((own.q[5] - (4.0 - 2.0 * PI)).abs() < 1e-9);
}

#[test]
fn dls_solves_the_stanford_arm_and_reports_failure() {
    let m = ArmModel::stanford();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let mut out = [0.0; 6];
    let mut failed = Vec::new();
    for _ in 0..200 {
        let q = random_q(&m, &mut rng);
        let target = flange_pose(&m, &q).unwrap();
        let q0: Vec<f64> = q
            .iter()
            .zip(m.joints())
            .map(|(v, j)| (v + rng.random_range(-0.2..0.2)).clamp(j.min_position, j.max_position))
            .collect();
        match ik::dls(&m, &target, &q0, &DlsOptions::default(), &mut out) {
            Ok(r) => {
                assert!(r.position_error < 1e-10 && r.orientation_error < 1e-10);
                let (dp, dr) = pose_error(&flange_pose(&m, &out).unwrap(), &target);
                assert!(dp < 1e-10 && dr < 1e-10);
                assert!(out
                    .iter()
                    .zip(m.joints())
                    .all(|(v, j)| *v >= j.min_position && *v <= j.max_position));
            }
            Err(IkError::NotConverged { .. }) => failed.push(q),
            Err(e) => panic!("{e}"),
        }
    }
    // A local method: near the shoulder singularity (q2 ≈ 0) with a joint driven onto its bound
    // it can stall. Say how often.
    eprintln!("DLS failed from {} of 200 starts: {failed:?}", failed.len());
    assert!(
        failed.len() <= 4,
        "DLS failed from {} of 200 starts: {failed:?}",
        failed.len()
    );
    // 5 m away: no convergence, a typed error.
    let far = Isometry3::from_parts(Translation3::new(5.0, 0.0, 0.0), UnitQuaternion::identity());
    let opts = DlsOptions {
        max_iterations: 100,
        ..DlsOptions::default()
    };
    match ik::dls(&m, &far, &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0], &opts, &mut out) {
        Err(IkError::NotConverged {
            iterations: 100,
            position_error,
            ..
        }) => assert!(position_error > 3.0),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        ik::dls(&m, &far, &[0.0; 5], &opts, &mut out),
        Err(IkError::Argument(_))
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    #[test]
    fn fk_of_ik_is_the_pose(q in proptest::array::uniform6(-1.0f64..1.0), which in 0usize..2) {
        let m = if which == 0 { ArmModel::puma560() } else { ArmModel::vicarm() };
        // Map [-1, 1] onto each joint's range (within one turn).
        let q: Vec<f64> = q.iter().zip(m.joints()).map(|(u, j)| {
            let lo = j.min_position.max(-PI);
            let hi = j.max_position.min(PI);
            lo + (u + 1.0) / 2.0 * (hi - lo)
        }).collect();
        let target = flange_pose(&m, &q).unwrap();
        let sols = ik::closed_form(&m, &target, None).unwrap();
        prop_assert!(!sols.is_empty());
        for s in sols.iter() {
            let (dp, dr) = pose_error(&flange_pose(&m, &s.q).unwrap(), &target);
            prop_assert!(dp < 1e-10 && dr < 1e-10, "{} {}: {:e} {:e}", m.name, s, dp, dr);
        }
    }
}
