use super::*;
use crate::arm::{DhConvention, DhLink, Drive, Inertia};
use nalgebra::Vector3;

/// A massless one-joint arm turning about the base z axis, its flange `l` m out along its
/// link (the flange's x axis along the link), under `gravity` (m/s², base frame).
fn one_link(l: f64, gravity: Vector3<f64>) -> ArmModel {
    let row = DhLink {
        a: l,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
    };
    let mut m = ArmModel::from_dh(
        "one",
        DhConvention::Standard,
        &[row],
        &[Inertia::zero()],
        &[(-10.0, 10.0)],
        &[Drive::ideal()],
        Isometry3::identity(),
    )
    .unwrap();
    m.set_gravity(gravity).unwrap();
    m
}

/// A point mass on a horizontal one-joint arm: `τ = m·L²·q̈` and, with gravity along the
/// base −y axis, `m·g·L·cos q` more; the centre of mass along the flange's x axis lengthens
/// the lever (catches a missing inertial term, gravity's sign, the first moment in the
/// wrong frame).
#[test]
fn a_point_mass_on_one_link_by_hand() {
    let (l, g, mass, cx) = (0.7, 9.81, 1.5, 0.1);
    let arm = one_link(l, Vector3::new(0.0, -g, 0.0));
    let phi = payload_parameters(&Payload::from_components(mass, [cx, 0.0, 0.0], [0.0; 6]));
    let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
    let (q, qd, qdd) = (0.3_f64, 2.0, 5.0);
    regressor(&arm, &[q], &[qd], &[qdd], &mut y).unwrap();
    let p = crate::arm::flange_pose(&arm, &[q])
        .unwrap()
        .translation
        .vector;
    assert!(
        (p - Vector3::new(l * q.cos(), l * q.sin(), 0.0)).norm() < 1e-12,
        "{p}"
    );
    let tau: f64 = (0..PAYLOAD_PARAMETERS).map(|k| y[0][k] * phi[k]).sum();
    let r = l + cx;
    let expected = mass * r * r * qdd + mass * g * r * q.cos();
    assert!(
        (tau - expected).abs() < 1e-12 * expected.abs(),
        "{tau} vs {expected}"
    );
    assert!(y[1..].iter().all(|row| row.iter().all(|&v| v == 0.0)));
}

/// Parameters of a payload: the second moments are about the flange origin (catches them
/// left about the centre of mass).
#[test]
fn parameters_take_the_moments_about_the_flange() {
    let p = payload_parameters(&Payload::from_components(
        2.0,
        [0.0, 0.0, 0.5],
        [0.1, 0.2, 0.3, 0.0, 0.0, 0.0],
    ));
    assert_eq!(p[..4], [2.0, 0.0, 0.0, 1.0]);
    assert!((p[4] - 0.6).abs() < 1e-15 && (p[5] - 0.7).abs() < 1e-15 && (p[6] - 0.3).abs() < 1e-15);
}

/// Least squares on exact data of a fixed regressor recovers the parameters, and the
/// covariance never grows past the prior however long nothing new comes (catches the
/// forgetting winding a variance up without bound).
#[test]
fn fits_exact_data_and_bounds_the_covariance() {
    let truth = [2.0, 0.04, -0.02, 0.1];
    let mut e = PayloadEstimator::new(PayloadEstimatorOptions {
        forgetting: 0.9,
        ..Default::default()
    })
    .unwrap();
    let rows: [[f64; PAYLOAD_PARAMETERS]; 4] = core::array::from_fn(|j| {
        core::array::from_fn(|k| {
            if k < 4 {
                (1.3 * ((j + 1) * (k + 1) * (k + 1)) as f64).sin() * 10.0
            } else {
                0.0
            }
        })
    });
    let z: [f64; 4] = core::array::from_fn(|j| (0..4).map(|k| rows[j][k] * truth[k]).sum());
    for _ in 0..300 {
        e.update(&rows, &z).unwrap();
    }
    let est = e.estimate().unwrap();
    for k in 0..4 {
        assert!(
            (est.parameters[k] - truth[k]).abs() < 1e-9,
            "{:?}",
            est.parameters
        );
    }
    // one direction only from now on: the others must stay bounded by their prior
    for _ in 0..10_000 {
        e.update(&rows[..1], &z[..1]).unwrap();
    }
    let std = e.parameter_std();
    assert!(std[0] <= 10.0 + 1e-12 && std[1] <= 1.0 + 1e-12, "{std:?}");
    assert!(e.parameters().iter().all(|v| v.is_finite()));
}
