use super::step::drive_torque;
use super::*;
use crate::arm::Drive;

#[test]
fn drive_torque_saturates_and_falls_with_speed() {
    let j = JointConst {
        tau_max: 10.0,
        no_load_speed: 2.0,
        ..Default::default()
    };
    assert_eq!(drive_torque(&j, 50.0, 0.0), 10.0);
    assert_eq!(drive_torque(&j, -50.0, 0.0), -10.0);
    assert!((drive_torque(&j, 50.0, 1.0) - 5.0).abs() < 1e-12);
    // Against the motion the full stall torque is available.
    assert_eq!(drive_torque(&j, -50.0, 1.0), -10.0);
    assert_eq!(drive_torque(&j, 50.0, 3.0), 0.0);
    let _ = Drive::ideal();
}

/// Whether the semi-implicit Euler recursion of `ẍ = −s·ω²x − 2·s·ζω·ẋ` (a contact of `ω`,
/// `ζ`, its terms scaled by `s`) at `ω·h = wh`, from `x = 1` at rest, has grown a
/// thousandfold after 5000 steps.
fn recursion_grows(wh: f64, zeta: f64, s: f64) -> bool {
    let (a, b) = (s * wh * wh, s * 2.0 * zeta * wh);
    let (mut x, mut u) = (1.0f64, 0.0f64); // u = h·ẋ
    for _ in 0..5000 {
        u += -a * x - b * u;
        x += u;
        if !(x.abs() < 1e3) {
            return true;
        }
    }
    false
}

#[test]
fn the_contact_test_follows_the_semi_implicit_euler_recursion() {
    for i in 1..=120 {
        let wh = 0.025 * i as f64;
        for k in 0..=40 {
            let zeta = 0.05 * k as f64;
            // Jury's test of the recursion: stable while (ωh)² + 4ζωh < 4 and ζωh < 1
            let (p, q) = ((wh * wh + 4.0 * zeta * wh) / 4.0, zeta * wh);
            if p < 0.98 && q < 0.98 {
                assert!(
                    !recursion_grows(wh, zeta, 1.0),
                    "ωh = {wh}, ζ = {zeta}: inside Jury's bound, yet it grew"
                );
            } else if p > 1.02 || q > 1.02 {
                assert!(
                    recursion_grows(wh, zeta, 1.0),
                    "ωh = {wh}, ζ = {zeta}: outside Jury's bound, yet it did not grow"
                );
            }
            // what the plant accepts keeps its margin: stable with both terms doubled (two
            // coupled joints in their stops at once, the gear contact's link share)
            if contact_keeps_half_margin(wh, zeta) {
                assert!(
                    !recursion_grows(wh, zeta, 2.0),
                    "ωh = {wh}, ζ = {zeta}: accepted, yet unstable with its terms doubled"
                );
            }
        }
    }
    // the end stop's default (50 Hz, ζ = 1) at one sub-step of 1 ms, up to 71 Hz there
    let wh = |f: f64| std::f64::consts::TAU * f * 1e-3;
    assert!(contact_keeps_half_margin(wh(50.0), 1.0) && contact_keeps_half_margin(wh(71.0), 1.0));
    assert!(!contact_keeps_half_margin(wh(72.0), 1.0));
    // the gear contact's default (200 Hz) at its five sub-steps
    assert!(contact_keeps_half_margin(
        std::f64::consts::TAU * 200.0 * 2e-4,
        1.0
    ));
}
