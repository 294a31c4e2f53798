//! The PUMA 560's dynamics against the numbers Corke's Robotics Toolbox (Python, 1.5.0) gives
//! for the same parameters (`gravload`, `inertia`), quoted to the digits it prints.

use armctl::arm::dynamics::{gravity, mass_matrix};
use armctl::arm::ArmModel;
use std::f64::consts::PI;

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol,
            "{what}[{i}] = {g}, toolbox {w} (all {got:?})"
        );
    }
}

#[test]
fn gravity_load_matches_the_toolbox() {
    // The toolbox uses g = 9.81 m/s² downward, as the model does.
    let model = ArmModel::puma560();
    assert_eq!(model.gravity().z, -9.81);
    let mut g = [0.0; 6];
    gravity(&model, &[0.0; 6], &mut g).unwrap();
    assert_close(
        &g,
        &[0.0, 37.484, 0.249, 0.0, 0.0, 0.0],
        5e-4,
        "gravload(qz)",
    );
    let qn = [0.0, PI / 4.0, -PI, 0.0, PI / 4.0, 0.0];
    gravity(&model, &qn, &mut g).unwrap();
    assert_close(
        &g,
        &[0.0, 31.64, 6.035, 0.0, 0.028, 0.0],
        5e-3,
        "gravload(qn)",
    );
}

#[test]
fn mass_matrix_diagonal_with_armature_matches_the_toolbox() {
    let model = ArmModel::puma560();
    let qn = [0.0, PI / 4.0, -PI, 0.0, PI / 4.0, 0.0];
    let mut m = [0.0; 36];
    mass_matrix(&model, &qn, &mut m).unwrap();
    let mut armature = [0.0; 6];
    model.armature(&mut armature).unwrap();
    let diag: Vec<f64> = (0..6).map(|i| m[i * 6 + i] + armature[i]).collect();
    assert_close(
        &diag,
        &[3.6594, 4.4137, 0.9378, 0.1925, 0.1713, 0.1941],
        5e-4,
        "diag M(qn)",
    );
}

#[test]
fn holding_torque_falls_as_the_forearm_is_raised() {
    // Sanity of sign and direction: at qr (arm straight up) joints 2 and 3 carry almost no load.
    let model = ArmModel::puma560();
    let mut g = [0.0; 6];
    gravity(&model, &[0.0, PI / 2.0, -PI / 2.0, 0.0, 0.0, 0.0], &mut g).unwrap();
    assert!(g[1].abs() < 3.0 && g[2].abs() < 1.0, "{g:?}");
}
