//! The plant's end stops (issue 10, item 3): a stiff, damped, one-sided contact on each joint's
//! link coordinate past its range, `τ_s = −k·(q − q_end) − c·q̇` (clipped so that it never pulls),
//! `k = (2π·end_stop_frequency)²·m`, `c = 2ζ·2π·end_stop_frequency·m`, `m = 1/(M⁻¹)_ii`.
//!
//! The stiffness the tests expect is worked out here from the arm's mass matrix
//! (`armctl::arm::dynamics::mass_matrix`) and the drives' armature, not read from the plant.
//! Each test names in its doc comment the wrong code it would catch.

use armctl::arm::dynamics::{gravity, mass_matrix};
use armctl::arm::ArmModel;
use armctl::nalgebra::{DMatrix, Vector3};
use armctl::sim::{Plant, PlantConfig, PlantState, SimError};
use std::f64::consts::TAU;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// The inertia the stop of `joint` acts against at `q`: `1/(M⁻¹)_ii`, with each rotor on `M`'s
/// diagonal unless it sits behind backlash (`rotors_behind_backlash`), as the plant has it.
fn effective_inertia(
    model: &ArmModel,
    q: &[f64],
    joint: usize,
    armature: bool,
    rotors_behind_backlash: bool,
) -> f64 {
    let n = model.dof();
    let mut m = vec![0.0; n * n];
    mass_matrix(model, q, &mut m).unwrap();
    let mut m = DMatrix::from_row_slice(n, n, &m);
    if armature {
        for (i, j) in model.joints().iter().enumerate() {
            let behind = rotors_behind_backlash && j.drive.backlash > 0.0;
            if !behind {
                m[(i, i)] += j.drive.armature();
            }
        }
    }
    let inv = m.try_inverse().unwrap();
    1.0 / inv[(joint, joint)]
}

fn stiffness(f: f64, m: f64) -> f64 {
    (TAU * f).powi(2) * m
}

/// Drives `joint` with the constant `tau` while a PD servo with gravity feed-forward holds the
/// other joints at `hold` (on the drive shaft: the rotor where there is backlash), for
/// `seconds`; calls `each` after every step.
fn drive_one(
    plant: &mut Plant,
    joint: usize,
    tau: f64,
    hold: &[f64],
    seconds: f64,
    mut each: impl FnMut(&PlantState),
) {
    let model = plant.model().clone();
    let n = model.dof();
    // PD gains per joint scaled by its own inertia at the start: 30 rad/s, critically damped
    let mut m = vec![0.0; n * n];
    mass_matrix(&model, &plant.state().position[..n], &mut m).unwrap();
    let scale: Vec<f64> = (0..n)
        .map(|i| m[i * n + i] + model.joints()[i].drive.armature())
        .collect();
    let steps = (seconds / plant.config().dt).round() as usize;
    let mut g = vec![0.0; n];
    let mut cmd = vec![0.0; n];
    for _ in 0..steps {
        let s = *plant.state();
        gravity(&model, &s.position[..n], &mut g).unwrap();
        for i in 0..n {
            cmd[i] = if i == joint {
                tau
            } else {
                g[i] + scale[i]
                    * (900.0 * (hold[i] - s.motor_position[i]) - 60.0 * s.motor_velocity[i])
            };
        }
        plant.step(&cmd).unwrap();
        each(plant.state());
    }
}

/// A plant of `model` at `Q0` with `joint` `inside` rad within its `upper` (or lower) end, at
/// rest, the brakes released.
fn near_the_end(
    model: ArmModel,
    cfg: PlantConfig,
    joint: usize,
    upper: bool,
    inside: f64,
) -> (Plant, [f64; 6], f64) {
    let j = &model.joints()[joint];
    let end = if upper {
        j.max_position
    } else {
        j.min_position
    };
    let mut q = Q0;
    q[joint] = if upper { end - inside } else { end + inside };
    let mut plant = Plant::new(model, cfg, 3).unwrap();
    plant.reset(&q, &[0.0; 6]).unwrap();
    plant.set_brakes(false);
    (plant, q, end)
}

/// Pressed into its stop, where `joint` comes to rest: `(penetration past the end (positive
/// into the stop), τ_net / k worked out independently, the stop's torque, the joint's last
/// speed, the largest speed over the last second)`.
fn rest_in_stop(
    model: ArmModel,
    cfg: PlantConfig,
    joint: usize,
    upper: bool,
    tau: f64,
) -> (f64, f64, f64, f64, f64) {
    let rotors_behind_backlash = cfg.backlash;
    let armature = cfg.armature;
    let f = cfg.end_stop_frequency;
    let (mut plant, hold, end) = near_the_end(model.clone(), cfg, joint, upper, 0.05);
    let push = if upper { tau } else { -tau };
    let mut late_speed = 0.0f64;
    let mut t = 0.0;
    drive_one(&mut plant, joint, push, &hold, 4.0, |s| {
        t = s.time;
        if t > 3.0 {
            late_speed = late_speed.max(s.velocity[joint].abs());
        }
    });
    let s = *plant.state();
    let q = &s.position[..6];
    let mut g = [0.0; 6];
    gravity(&model, q, &mut g).unwrap();
    let k = stiffness(
        f,
        effective_inertia(&model, q, joint, armature, rotors_behind_backlash),
    );
    // at rest: drive − gravity's hold + stop = 0, so the stop takes τ − g
    let net = (push - g[joint]).abs();
    let past = if upper {
        s.position[joint] - end
    } else {
        end - s.position[joint]
    };
    (
        past,
        net / k,
        s.stop_torque[joint],
        s.velocity[joint],
        late_speed,
    )
}

/// The configuration of the exact checks: every effect on but friction and brakes (so that the
/// rest position is the spring's alone).
fn frictionless() -> PlantConfig {
    PlantConfig {
        brakes: false,
        ..PlantConfig::default().with_friction(false)
    }
}

/// (a) A joint driven at constant torque into its upper or lower stop comes to rest `τ_net/k`
/// past the end, within 10 %, with `k` from the arm's own mass matrix: for the PUMA 560 (no
/// backlash: its rotors on `M`'s diagonal) and the VIC-ARM (backlash: the stop on the link,
/// against the link's inertia alone), base joint at both ends, and gravity-loaded shoulder or
/// elbow joints (the VIC-ARM's, without rotors on `M`'s diagonal, are coupled enough that
/// `M_ii` is 18 % and 100 % above `1/(M⁻¹)_ii`). Catches a stop that is not there or acts on the wrong coordinate (the rotor), a
/// stiffness not scaled by the inertia, scaled by `M_ii` instead of `1/(M⁻¹)_ii` or by the
/// wrong rotors, in Hz instead of rad/s (40× too soft), a stop at the wrong end or with the
/// wrong sign (it would pull the joint on), and a joint that does not come to rest.
#[test]
fn a_joint_driven_into_its_stop_rests_tau_over_k_past_it() {
    let cases = [
        ("PUMA 560 base, upper", ArmModel::puma560(), 0, true, 50.0),
        ("PUMA 560 base, lower", ArmModel::puma560(), 0, false, 50.0),
        (
            "PUMA 560 elbow (gravity), upper",
            ArmModel::puma560(),
            2,
            true,
            40.0,
        ),
        ("VIC-ARM base, upper", ArmModel::vicarm(), 0, true, 6.0),
        ("VIC-ARM base, lower", ArmModel::vicarm(), 0, false, 6.0),
        (
            "VIC-ARM shoulder (gravity), lower",
            ArmModel::vicarm(),
            1,
            false,
            8.0,
        ),
        (
            "VIC-ARM elbow (gravity), upper",
            ArmModel::vicarm(),
            2,
            true,
            6.0,
        ),
    ];
    for (what, model, joint, upper, tau) in cases {
        let (past, expected, stop, speed, late) =
            rest_in_stop(model, frictionless(), joint, upper, tau);
        println!("{what}: {past:.4e} rad past the end, τ_net/k = {expected:.4e} rad ({:+.3} %), stop torque {stop:.3} N·m, last speed {speed:.1e} rad/s", 100.0 * (past / expected - 1.0));
        assert!(
            past > 0.0,
            "{what}: the joint is not in its stop ({past} rad)"
        );
        assert!(
            (past / expected - 1.0).abs() < 0.10,
            "{what}: {past} rad past the end, τ_net/k = {expected} rad"
        );
        // the stop pushes back, towards the range
        assert!(
            if upper { stop < 0.0 } else { stop > 0.0 },
            "{what}: stop torque {stop}"
        );
        assert!(
            late < 1e-3,
            "{what}: still moving at {late} rad/s in its last second"
        );
    }
}

/// (a, friction) With friction and stiction on, the brakes released, a joint pressed into its
/// stop settles and stays: still for the whole last second (the PUMA joint is held by stiction
/// at exactly zero speed; the VIC-ARM's link, free behind its backlash, stops as the damped
/// stop and teeth let it), within the band its breakaway allows, `(τ_net ± F_s)/k`. Catches a
/// stop added after the friction solve (the held joint would be pushed through it, or the
/// contact would chatter against stiction), and a stop whose damper feeds energy into the
/// contact.
#[test]
fn with_friction_a_joint_in_its_stop_settles_without_chatter_or_drift() {
    for (what, model, tau) in [
        ("PUMA 560", ArmModel::puma560(), 50.0),
        ("VIC-ARM", ArmModel::vicarm(), 6.0),
    ] {
        let joint = 0;
        let breakaway = model.joints()[joint].drive.stiction_link(true);
        let cfg = PlantConfig::default();
        let f = cfg.end_stop_frequency;
        let (mut plant, hold, end) = near_the_end(model.clone(), cfg, joint, true, 0.05);
        let mut last = Vec::new();
        drive_one(&mut plant, joint, tau, &hold, 4.0, |s| {
            if s.time > 3.0 {
                last.push((s.position[joint], s.velocity[joint], s.stuck[joint]));
            }
        });
        let q = plant.state().position;
        let k = stiffness(f, effective_inertia(&model, &q[..6], joint, true, true));
        let past = q[joint] - end;
        let (lo, hi) = ((tau - breakaway) / k, (tau + breakaway) / k);
        let drift = last
            .iter()
            .map(|x| (x.0 - q[joint]).abs())
            .fold(0.0, f64::max);
        let speed = last.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
        println!("{what}: {past:.4e} rad past the end, band [{lo:.4e}, {hi:.4e}] rad; over the last second drift {drift:.1e} rad, speed {speed:.1e} rad/s, stuck {}", last.iter().all(|x| x.2));
        assert!(
            past > 0.0 && past >= lo * 0.999 && past <= hi * 1.001,
            "{what}: {past} rad past the end, outside [{lo}, {hi}]"
        );
        assert!(
            drift < 1e-9 && speed < 1e-6,
            "{what}: drift {drift} rad, speed {speed} rad/s in the last second"
        );
        if model.joints()[joint].drive.backlash == 0.0 {
            assert!(
                last.iter().all(|x| x.2 && x.1 == 0.0),
                "{what}: the joint should be held by stiction"
            );
        }
    }
}

/// A plant that throws `joint` of `model` at `v` (rad/s) into its upper stop (lower for a
/// negative `v`) from `before` rad before it, gravity and friction off, no torque: `(speed on
/// arrival, the greatest penetration, speed on leaving (signed: against `v`), the stop's torque
/// of the wrong sign at its worst, the energy bound on the penetration)`. The bound is
/// `½·m·v² ≥ ½·k·x²`, `x ≤ v/ω`, as the integration keeps it: semi-implicit Euler conserves
/// `v² − h·ω²·x·v + ω²·x²` rather than `v² + ω²·x²`, whose largest `x` is
/// `v/(ω·√(1 − (ω·h/2)²))` (1.3 % more at 50 Hz and 1 ms).
fn throw(
    model: ArmModel,
    joint: usize,
    v: f64,
    zeta: f64,
    before: f64,
) -> (f64, f64, f64, f64, f64) {
    let mut model = model;
    model.set_gravity(Vector3::zeros()).unwrap();
    let cfg = PlantConfig {
        armature: true,
        end_stops: true,
        end_stop_damping_ratio: zeta,
        ..PlantConfig::rigid_body()
    };
    let omega = TAU * cfg.end_stop_frequency;
    let wh = omega * cfg.dt;
    let upper = v > 0.0;
    let (mut plant, q0, end) = near_the_end(model, cfg, joint, upper, before);
    let mut qd0 = [0.0; 6];
    qd0[joint] = v;
    plant.reset(&q0, &qd0).unwrap();
    let sign = v.signum();
    let (mut arrival, mut deepest, mut leaving, mut pulling) = (f64::NAN, 0.0f64, f64::NAN, 0.0f64);
    let mut prev = *plant.state();
    for _ in 0..200 {
        plant.step(&[0.0; 6]).unwrap();
        let s = *plant.state();
        let past = sign * (s.position[joint] - end);
        if past > 0.0 && arrival.is_nan() {
            arrival = prev.velocity[joint].abs();
        }
        deepest = deepest.max(past);
        // the stop may only push back: negative at the upper end, positive at the lower
        pulling = pulling.max(sign * s.stop_torque[joint]);
        if past <= 0.0 && !arrival.is_nan() && leaving.is_nan() {
            leaving = -sign * s.velocity[joint];
        }
        prev = s;
    }
    (
        arrival,
        deepest,
        leaving,
        pulling,
        arrival / (omega * (1.0 - wh * wh / 4.0).sqrt()),
    )
}

/// (b) A joint thrown into its stop (gravity, friction and drives' torque off) comes back out
/// slower than it went in (restitution between 0 and 1 at the default critical damping: the
/// continuous contact's is e⁻² = 0.135, the 1 ms step's 0.06 to 0.16 as the arrival falls
/// within it) and never goes past the end by more than the stop's spring can take of its
/// kinetic energy, `½·m·v² ≥ ½·k·x²`, i.e. `x ≤ v·√(m/k) = v/ω` (as integrated, see `throw`);
/// undamped (ζ = 0) it comes back at the speed it came in and reaches that bound. Each from
/// five starts, so that the arrival falls at five points of a step. Catches a damper of the
/// wrong sign (restitution above 1), a damper that is not clipped (it pulls the joint into the
/// stop and holds it: restitution 0, a torque of the wrong sign), a stiffness too soft for its
/// frequency (past the bound), and a stiffness other than `ω²·m` (the undamped depth off the
/// bound).
#[test]
fn a_joint_thrown_into_its_stop_comes_back_slower_within_the_energy_bound() {
    for (what, model, joint) in [
        ("PUMA 560", ArmModel::puma560(), 0),
        ("VIC-ARM", ArmModel::vicarm(), 0),
        ("PUMA 560 wrist", ArmModel::puma560(), 4),
    ] {
        for v in [2.0, -2.0] {
            let (mut e_range, mut depth_range) = ((f64::INFINITY, 0.0f64), (f64::INFINITY, 0.0f64));
            for phase in 0..5 {
                let before = 0.02 + 0.0004 * phase as f64;
                let (arrival, deepest, leaving, pulling, bound) =
                    throw(model.clone(), joint, v, 1.0, before);
                let e = leaving / arrival;
                e_range = (e_range.0.min(e), e_range.1.max(e));
                depth_range = (
                    depth_range.0.min(deepest / bound),
                    depth_range.1.max(deepest / bound),
                );
                assert!(e > 0.0 && e < 0.5, "{what}, v = {v}: restitution {e}");
                assert!(
                    deepest > 0.0 && deepest <= bound * 1.005,
                    "{what}, v = {v}: {deepest} rad past the end, bound {bound}"
                );
                assert_eq!(
                    pulling, 0.0,
                    "{what}, v = {v}: the stop pulled the joint in"
                );
                let (arrival, deepest, leaving, pulling, bound) =
                    throw(model.clone(), joint, v, 0.0, before);
                let e = leaving / arrival;
                assert!(
                    (e - 1.0).abs() < 0.01,
                    "{what}, v = {v}, undamped: restitution {e}"
                );
                assert!(
                    deepest <= bound * 1.005 && deepest >= bound * 0.97,
                    "{what}, v = {v}, undamped: {deepest} rad past the end, bound {bound}"
                );
                assert_eq!(pulling, 0.0);
            }
            println!(
                "{what}, v = {v}: restitution {:.3} to {:.3}, deepest {:.3} to {:.3} of the bound",
                e_range.0, e_range.1, depth_range.0, depth_range.1
            );
        }
    }
}

/// (c) Without end stops (`end_stops: false`) the joint of (a) runs on past its range, as the
/// plant did before: the stop of (a) is what holds it. Catches a flag that does not turn the
/// stops off (and shows that (a) fails without the feature).
#[test]
fn without_end_stops_the_joint_passes_its_range() {
    for (what, model, tau) in [
        ("PUMA 560", ArmModel::puma560(), 50.0),
        ("VIC-ARM", ArmModel::vicarm(), 6.0),
    ] {
        let (past, expected, stop, _, _) = rest_in_stop(
            model,
            PlantConfig {
                end_stops: false,
                ..frictionless()
            },
            0,
            true,
            tau,
        );
        println!("{what} without stops: {past:.3} rad past the end after 4 s (with them: {expected:.2e})");
        assert!(past > 1.0, "{what}: only {past} rad past the end");
        assert_eq!(stop, 0.0);
    }
}

/// The deviation from the rest penetration of a PUMA base joint pressed into its stop with
/// 50 N·m, friction off, at one sub-step of 1 ms: started at rest twice as deep as it rests,
/// `(largest deviation over the first 0.1 s, over the last second)` of a 10 s run.
fn ring_down(f: f64, zeta: f64) -> (f64, f64) {
    let model = ArmModel::puma560();
    let cfg = PlantConfig {
        end_stop_frequency: f,
        end_stop_damping_ratio: zeta,
        substeps: 1,
        ..frictionless()
    };
    assert_eq!(cfg.dt, 1e-3);
    let (joint, tau) = (0, 50.0);
    let end = model.joints()[joint].max_position;
    let mut q = Q0;
    q[joint] = end;
    let x_eq = tau / stiffness(f, effective_inertia(&model, &q, joint, true, false));
    q[joint] = end + 2.0 * x_eq;
    let mut plant = Plant::new(model, cfg, 1).unwrap();
    plant.reset(&q, &[0.0; 6]).unwrap();
    let (mut early, mut late) = (0.0f64, 0.0f64);
    drive_one(&mut plant, joint, tau, &Q0, 10.0, |s| {
        let dev = (s.position[joint] - end - x_eq).abs();
        if s.time <= 0.1 {
            early = early.max(dev);
        }
        if s.time > 9.0 {
            late = late.max(dev);
        }
    });
    (early / x_eq, late / x_eq)
}

/// (d) At one sub-step of 1 ms the stop is stable: a joint at rest in its stop, disturbed, rings
/// down and stays (no growth over 10 s) at the default 50 Hz, and at the highest frequency the
/// plant accepts there (71 Hz at ζ = 1); undamped (ζ = 0, 200 Hz) its oscillation stays bounded.
/// Catches a bound looser than the semi-implicit Euler recursion's (a frequency it accepts
/// would grow) and a damper of the wrong sign.
#[test]
fn the_stop_is_stable_at_one_sub_step_of_a_millisecond() {
    for (f, zeta) in [(50.0, 1.0), (71.0, 1.0), (200.0, 0.0)] {
        let (early, late) = ring_down(f, zeta);
        println!("{f} Hz, ζ = {zeta}: deviation from rest over the first 0.1 s {early:.3e}, over the last second {late:.3e} (of the rest penetration)");
        if zeta > 0.0 {
            assert!(
                early <= 1.0 + 1e-9,
                "{f} Hz: the deviation grew to {early} of the rest penetration"
            );
            assert!(
                late < 1e-6,
                "{f} Hz: still {late} of the rest penetration off after 9 s"
            );
        } else {
            // semi-implicit Euler's orbit reaches 1/√(1 − (ωh/2)²) of its start (1.29 here)
            // and stays on it
            assert!(
                late <= early * (1.0 + 1e-3),
                "{f} Hz undamped: the oscillation grew from {early} to {late}"
            );
        }
    }
}

fn refused_setting(model: ArmModel, cfg: PlantConfig) -> (&'static str, String) {
    match Plant::new(model, cfg, 1) {
        Err(
            e @ SimError::InvalidConfig(armctl::InvalidSetting {
                quantity,
                joint: None,
                ..
            }),
        ) => (quantity, e.to_string()),
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
}

/// (e) A frequency that is NaN, zero, negative or infinite, a damping ratio that is NaN or
/// negative, and a frequency too high for the sub-step (100 Hz at one sub-step of 1 ms; 400 Hz
/// at the VIC-ARM's five) are refused as typed errors naming the setting, as are their limits
/// for a stiffer damping; more sub-steps, or stops off, or no finite end, take them. Catches a
/// missing check (NaN would be integrated), a stability test at the wrong sub-step (the
/// backlash sub-step for an arm without backlash or the reverse), one that ignores the damping
/// ratio, and a refusal of plants that can never touch a stop.
#[test]
fn bad_end_stop_settings_are_typed_errors_naming_the_setting() {
    let puma = ArmModel::puma560;
    for f in [f64::NAN, 0.0, -50.0, f64::INFINITY] {
        let (q, text) = refused_setting(
            puma(),
            PlantConfig {
                end_stop_frequency: f,
                ..Default::default()
            },
        );
        assert_eq!(q, "end_stop_frequency");
        assert!(text.contains("must be finite and positive"), "{text}");
        // refused even with the stops off, as a bad backlash_frequency is
        assert_eq!(
            refused_setting(
                puma(),
                PlantConfig {
                    end_stop_frequency: f,
                    end_stops: false,
                    ..Default::default()
                }
            )
            .0,
            "end_stop_frequency"
        );
    }
    for z in [f64::NAN, -1.0, f64::NEG_INFINITY] {
        let (q, text) = refused_setting(
            puma(),
            PlantConfig {
                end_stop_damping_ratio: z,
                ..Default::default()
            },
        );
        assert_eq!(q, "end_stop_damping_ratio");
        assert!(text.contains("must be finite and non-negative"), "{text}");
    }
    // too stiff for the sub-step: one of 1 ms without backlash (PUMA), dt/5 with (VIC-ARM)
    let too_stiff = [
        (puma(), 100.0, 1.0),
        (puma(), 75.0, 1.0),
        (puma(), 230.0, 0.0),
        (puma(), 60.0, 3.0),
        (ArmModel::vicarm(), 400.0, 1.0),
    ];
    for (model, f, zeta) in too_stiff {
        let cfg = PlantConfig {
            end_stop_frequency: f,
            end_stop_damping_ratio: zeta,
            ..Default::default()
        };
        let (q, text) = refused_setting(model.clone(), cfg);
        assert_eq!(q, "end_stop_frequency", "{text}");
        assert!(text.starts_with(&format!("end_stop_frequency = {f} is invalid: the end-stop contact would not be stable at this sub-step")), "{text}");
        Plant::new(
            model.clone(),
            PlantConfig {
                end_stops: false,
                ..cfg
            },
            1,
        )
        .expect("no stops, no stop to integrate");
        Plant::new(
            model,
            PlantConfig {
                substeps: 8,
                backlash_substeps: 40,
                ..cfg
            },
            1,
        )
        .expect("more sub-steps integrate it");
    }
    // what is accepted at the defaults' sub-steps
    for (model, f, zeta) in [
        (puma(), 50.0, 1.0),
        (puma(), 71.0, 1.0),
        (puma(), 220.0, 0.0),
        (ArmModel::vicarm(), 350.0, 1.0),
    ] {
        Plant::new(
            model,
            PlantConfig {
                end_stop_frequency: f,
                end_stop_damping_ratio: zeta,
                ..Default::default()
            },
            1,
        )
        .unwrap();
    }
    // an arm without a finite end never touches a stop: its plant is not refused for one
    let mut open = puma();
    for i in 0..6 {
        open.set_joint_range(i, f64::NEG_INFINITY, f64::INFINITY)
            .unwrap();
    }
    Plant::new(
        open,
        PlantConfig {
            end_stop_frequency: 1e4,
            ..Default::default()
        },
        1,
    )
    .unwrap();
}

/// (f) A joint with an infinite range never feels a stop, and neither does the open side of a
/// half-open range: driven several radians on, its stop torque is zero throughout and every bit
/// of the run is the run without end stops; the closed side still stops it. Catches a stop at
/// an infinite end (`k·(q − ∞)` is NaN or −∞), a contact that acts (or damps) within the range,
/// and a one-sided range treated as two-sided.
#[test]
fn a_joint_without_a_finite_end_never_feels_a_stop() {
    for (lo, hi, tau, touches) in [
        (f64::NEG_INFINITY, f64::INFINITY, 50.0, false),
        (f64::NEG_INFINITY, f64::INFINITY, -50.0, false),
        (-1.0, f64::INFINITY, 50.0, false),
        (-1.0, f64::INFINITY, -50.0, true),
    ] {
        let mut model = ArmModel::puma560();
        model.set_joint_range(0, lo, hi).unwrap();
        let run = |end_stops: bool| {
            let mut plant = Plant::new(
                model.clone(),
                PlantConfig {
                    end_stops,
                    ..PlantConfig::default()
                },
                3,
            )
            .unwrap();
            plant.reset(&Q0, &[0.0; 6]).unwrap();
            plant.set_brakes(false);
            let mut states = Vec::new();
            drive_one(&mut plant, 0, tau, &Q0, 3.0, |s| states.push(*s));
            states
        };
        let (with, without) = (run(true), run(false));
        let last = with.last().unwrap().position[0];
        println!("range [{lo}, {hi}], τ = {tau}: at {last:.3} rad after 3 s");
        if touches {
            assert!(
                with.iter().any(|s| s.stop_torque[0] > 0.0) && (last + 1.0).abs() < 1e-2,
                "the lower stop should hold it at -1 rad: {last}"
            );
        } else {
            // past where the PUMA's own ±160° would have stopped it
            assert!(last.abs() > 2.8, "the joint should have run far: {last}");
            assert!(with.iter().all(|s| s.stop_torque[0] == 0.0));
            for (k, (a, b)) in with.iter().zip(&without).enumerate() {
                assert!(
                    a.position
                        .iter()
                        .chain(&a.velocity)
                        .chain(&a.motor_velocity)
                        .zip(
                            b.position
                                .iter()
                                .chain(&b.velocity)
                                .chain(&b.motor_velocity)
                        )
                        .all(|(x, y)| x.to_bits() == y.to_bits()),
                    "step {k}: bits differ"
                );
            }
        }
    }
}

/// A run that stays within every range is bit for bit the run without end stops, its readings
/// included: the VIC-ARM with backlash (the stops on the link, behind the teeth) and the PUMA
/// with its stiction, under commands that move and reverse every joint. Catches a contact term
/// added within range, and a stop that changes any other path of the step.
#[test]
fn within_the_ranges_every_bit_is_the_run_without_stops() {
    for (what, model, amp) in [
        (
            "VIC-ARM",
            ArmModel::vicarm(),
            [3.0, 6.0, 3.0, 0.5, 0.5, 0.2],
        ),
        (
            "PUMA 560",
            ArmModel::puma560(),
            [30.0, 40.0, 15.0, 3.0, 3.0, 2.0],
        ),
    ] {
        let run = |end_stops: bool| {
            let mut plant = Plant::new(
                model.clone(),
                PlantConfig {
                    end_stops,
                    ..PlantConfig::default()
                },
                9,
            )
            .unwrap();
            plant.reset(&Q0, &[0.0; 6]).unwrap();
            let n = plant.dof();
            let mut out = Vec::new();
            let mut g = [0.0; 6];
            for k in 0..3000 {
                let s = *plant.state();
                gravity(plant.model(), &s.position[..n], &mut g).unwrap();
                let t = k as f64 * 1e-3;
                let cmd: Vec<f64> = (0..n)
                    .map(|i| {
                        g[i] + amp[i] * (TAU * (0.7 + 0.37 * i as f64) * t).sin()
                            - 2.0 * amp[i] * s.velocity[i]
                    })
                    .collect();
                plant.step(&cmd).unwrap();
                let m = plant.measure();
                let s = plant.state();
                for i in 0..n {
                    assert!(
                        s.position[i] > plant.model().joints()[i].min_position
                            && s.position[i] < plant.model().joints()[i].max_position,
                        "{what}: joint {i} left its range at step {k}"
                    );
                    out.extend(
                        [
                            s.position[i],
                            s.velocity[i],
                            s.motor_position[i],
                            s.motor_velocity[i],
                            s.drive_torque[i],
                            s.gear_torque[i],
                            m.position[i],
                            m.velocity[i],
                        ]
                        .map(f64::to_bits),
                    );
                }
            }
            out
        };
        assert!(run(true) == run(false), "{what}: the runs differ");
    }
}

/// A snapshot of a plant with end stops is not restored into one without, nor into one whose
/// stop has another frequency or damping: the settings are part of the plant's identity.
/// Catches settings left out of the configuration digest.
#[test]
fn the_end_stop_settings_are_part_of_the_plants_identity() {
    let base = PlantConfig::default();
    let snapshot = Plant::new(ArmModel::puma560(), base, 1).unwrap().snapshot();
    for other in [
        PlantConfig {
            end_stops: false,
            ..base
        },
        PlantConfig {
            end_stop_frequency: 40.0,
            ..base
        },
        PlantConfig {
            end_stop_damping_ratio: 0.5,
            ..base
        },
    ] {
        let mut plant = Plant::new(ArmModel::puma560(), other, 1).unwrap();
        assert!(
            matches!(
                plant.restore(&snapshot),
                Err(SimError::ForeignSnapshot { .. })
            ),
            "{other:?}"
        );
    }
    Plant::new(ArmModel::puma560(), base, 2)
        .unwrap()
        .restore(&snapshot)
        .unwrap();
}

/// A configuration written before the end stops existed reads with their defaults (on, 50 Hz,
/// ζ = 1). Catches new fields without serde defaults (every stored configuration would fail to
/// read).
#[test]
fn a_configuration_without_the_end_stop_keys_reads_with_their_defaults() {
    let mut json = serde_json::to_value(PlantConfig::default()).unwrap();
    let map = json.as_object_mut().unwrap();
    for key in ["end_stops", "end_stop_frequency", "end_stop_damping_ratio"] {
        assert!(map.remove(key).is_some(), "{key} is serialised");
    }
    let read: PlantConfig = serde_json::from_value(json).unwrap();
    assert_eq!(read, PlantConfig::default());
    assert!(
        read.end_stops && read.end_stop_frequency == 50.0 && read.end_stop_damping_ratio == 1.0
    );
    assert!(
        !PlantConfig::rigid_body().end_stops,
        "the rigid body alone has no stops"
    );
}
