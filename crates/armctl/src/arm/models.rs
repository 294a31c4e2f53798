//! Built-in arm models. Every number says where it comes from or why it was chosen.

use super::model::{ArmModel, DhConvention, DhLink, Drive, Inertia, JointKind};
use nalgebra::Isometry3;
use std::f64::consts::FRAC_PI_2;

const DEG: f64 = std::f64::consts::PI / 180.0;

impl ArmModel {
    /// The Unimation PUMA 560 in standard DH, as shipped in Corke's Robotics Toolbox for Python
    /// 1.5.0 (`models/DH/Puma560.py`, citing Corke & Armstrong-Hélouvry, ICRA 1994; joint
    /// ranges from Wang & Chen, IEEE T-RA 7(4), 1991). Masses, centres of mass, inertias, rotor
    /// inertias, gear ratios, viscous and Coulomb friction are the toolbox's; the base is
    /// lifted by the toolbox's 0.67183 m (26.45 in).
    ///
    /// Not published, and so chosen here:
    /// * torque constants 0.26 N·m/A (joints 1–3) and 0.09 N·m/A (joints 4–6), the order of the
    ///   PUMA's servo motors, with current limits set so that the stall torques at the joints
    ///   are the 97.6, 186.4, 89.4, 24.2, 20.1, 21.3 N·m commonly quoted for the PUMA 560 in
    ///   the torque-limited trajectory literature;
    /// * no-load speeds of 2.5, 2.5, 3.0, 5.0, 5.0, 5.0 rad/s, about 1.3× the arm's rated joint
    ///   speeds, so that velocity saturates early, as the paper reports of its arm;
    /// * breakaway friction 1.3× Coulomb (a typical ratio for geared DC drives);
    /// * brakes on every joint holding 1.5× the largest gravity torque of joints 2 and 3
    ///   (about 60 N·m and 10 N·m), and 10 N·m on the others; no backlash (the PUMA's gears
    ///   are preloaded).
    pub fn puma560() -> Self {
        let table = [
            (0.0, 0.0, FRAC_PI_2),
            (0.0, 0.4318, 0.0),
            (0.15005, 0.0203, -FRAC_PI_2),
            (0.4318, 0.0, FRAC_PI_2),
            (0.0, 0.0, -FRAC_PI_2),
            (0.0, 0.0, 0.0),
        ]
        .map(|(d, a, alpha)| DhLink {
            a,
            alpha,
            d,
            theta: 0.0,
            kind: JointKind::Revolute,
        });
        let links = [
            Inertia::from_components(0.0, [0.0, 0.0, 0.0], [0.0, 0.35, 0.0, 0.0, 0.0, 0.0]),
            Inertia::from_components(
                17.4,
                [-0.3638, 0.006, 0.2275],
                [0.13, 0.524, 0.539, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                4.8,
                [-0.0203, -0.0141, 0.070],
                [0.066, 0.086, 0.0125, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.82,
                [0.0, 0.019, 0.0],
                [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.34,
                [0.0, 0.0, 0.0],
                [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.09,
                [0.0, 0.0, 0.032],
                [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0],
            ),
        ];
        let ranges = [
            (-160.0, 160.0),
            (-45.0, 225.0),
            (-225.0, 45.0),
            (-110.0, 170.0),
            (-100.0, 100.0),
            (-266.0, 266.0),
        ]
        .map(|(lo, hi)| (lo * DEG, hi * DEG));
        // (Jm, |G|, B, Tc+, Tc-) motor side, from the toolbox.
        let motor = [
            (200e-6, 62.6111, 1.48e-3, 0.395, 0.435),
            (200e-6, 107.815, 0.817e-3, 0.126, 0.071),
            (200e-6, 53.7063, 1.38e-3, 0.132, 0.105),
            (33e-6, 76.0364, 71.2e-6, 11.2e-3, 16.9e-3),
            (33e-6, 71.923, 82.6e-6, 9.26e-3, 14.5e-3),
            (33e-6, 76.686, 36.7e-6, 3.96e-3, 10.5e-3),
        ];
        let stall = [97.6, 186.4, 89.4, 24.2, 20.1, 21.3];
        let kt = [0.26, 0.26, 0.26, 0.09, 0.09, 0.09];
        let no_load = [2.5, 2.5, 3.0, 5.0, 5.0, 5.0];
        let brake = [10.0, 60.0, 10.0, 10.0, 10.0, 10.0];
        let mut drives = [Drive::ideal(); 6];
        for i in 0..6 {
            let (jm, g, b, tcp, tcn) = motor[i];
            drives[i] = Drive {
                gear_ratio: g,
                rotor_inertia: jm,
                viscous: b,
                coulomb_positive: tcp,
                coulomb_negative: tcn,
                stiction_positive: 1.3 * tcp,
                stiction_negative: 1.3 * tcn,
                torque_constant: kt[i],
                current_limit: stall[i] / (kt[i] * g),
                no_load_speed: no_load[i],
                max_speed: f64::INFINITY,
                brake_torque: brake[i],
                backlash: 0.0,
            };
        }
        ArmModel::from_dh(
            "puma560",
            DhConvention::Standard,
            &table,
            &links,
            &ranges,
            &drives,
            Isometry3::translation(0.0, 0.0, 0.67183),
        )
        .expect("the built-in PUMA 560 table is valid")
    }
}

/// A solid cylinder of mass `m` (kg), radius `r` (m) and length `l` (m) whose axis is the body
/// frame's `axis` (0 = x, 1 = y, 2 = z), centred at `com` (m): inertia about its centre
/// `m r²/2` about its axis and `m (3r² + l²)/12` across it (kg·m²).
fn cylinder(m: f64, r: f64, l: f64, axis: usize, com: [f64; 3]) -> Inertia {
    let along = m * r * r / 2.0;
    let across = m * (3.0 * r * r + l * l) / 12.0;
    let mut i = [across, across, across, 0.0, 0.0, 0.0];
    i[axis] = along;
    Inertia::from_components(m, com, i)
}

impl ArmModel {
    /// The PUMA 560 in modified (Craig) DH, Armstrong, Khatib & Burdick 1986, as in Corke's
    /// MATLAB toolbox `models/mdl_puma560akb.m` (see `reference/puma560.md` §2): geometry, masses,
    /// centres of mass, inertias, rotor inertias and gear-ratio magnitudes are that file's.
    ///
    /// Not in the source, and so chosen here:
    /// * friction: none (the file says "unknown");
    /// * torque limits: none (infinite current limit, as in the file);
    /// * joint ranges: the standard model's (Wang & Chen 1991) with those of joints 2 and 3
    ///   mirrored (−225°…45° and −45°…225°), because this convention turns them the other way
    ///   (its ready pose is `[0, −π/2, π/2, 0, 0, 0]`, the standard one's `[0, π/2, −π/2, …]`);
    /// * base at the origin (the file has no base offset: frame 0 is at the shoulder height).
    ///
    /// The geometry is not that of [`ArmModel::puma560`] to the millimetre: AKB's d4 = 0.4331 m
    /// against 0.4318 m, so the two do not put the flange at the same place for the same arm
    /// posture.
    pub fn puma560_modified() -> Self {
        // (a_{i-1}, α_{i-1}, d_i) per row, θ = q.
        let table = [
            (0.0, 0.0, 0.0),
            (0.0, -FRAC_PI_2, 0.2435),
            (0.4318, 0.0, -0.0934),
            (-0.0203, FRAC_PI_2, 0.4331),
            (0.0, -FRAC_PI_2, 0.0),
            (0.0, FRAC_PI_2, 0.0),
        ]
        .map(|(a, alpha, d)| DhLink {
            a,
            alpha,
            d,
            theta: 0.0,
            kind: JointKind::Revolute,
        });
        let links = [
            Inertia::from_components(0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.35, 0.0, 0.0, 0.0]),
            Inertia::from_components(
                17.4,
                [0.068, 0.006, -0.016],
                [0.13, 0.524, 0.539, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                4.8,
                [0.0, -0.070, 0.014],
                [0.066, 0.0125, 0.066, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.82,
                [0.0, 0.0, -0.019],
                [1.8e-3, 1.8e-3, 1.3e-3, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.34,
                [0.0, 0.0, 0.0],
                [0.3e-3, 0.3e-3, 0.4e-3, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.09,
                [0.0, 0.0, 0.032],
                [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0],
            ),
        ];
        let ranges = [
            (-160.0, 160.0),
            (-225.0, 45.0),
            (-45.0, 225.0),
            (-110.0, 170.0),
            (-100.0, 100.0),
            (-266.0, 266.0),
        ]
        .map(|(lo, hi)| (lo * DEG, hi * DEG));
        let jm = [291e-6, 409e-6, 299e-6, 35e-6, 35e-6, 35e-6];
        let g = [62.6111, 107.815, 53.7063, 76.0364, 71.923, 76.686];
        let drives = std::array::from_fn::<_, 6, _>(|i| Drive {
            gear_ratio: g[i],
            rotor_inertia: jm[i],
            ..Drive::ideal()
        });
        ArmModel::from_dh(
            "puma560_akb",
            DhConvention::Modified,
            &table,
            &links,
            &ranges,
            &drives,
            Isometry3::identity(),
        )
        .expect("the built-in PUMA 560 (AKB) table is valid")
    }

    /// Scheinman's Stanford arm (RRPRRR), as in Corke's Robotics Toolbox for Python
    /// (`roboticstoolbox/models/DH/Stanford.py`, GitHub petercorke/robotics-toolbox-python):
    /// standard DH kinematics from Stanford AIM-177 fig. 2.3; masses, centres of mass and
    /// inertias from Paul 1981 (*Robot Manipulators*, tables 6.5–6.6); joint ranges ±170°
    /// (joint 5 ±90°) and the boom's 12…50 in (0.3048…1.27 m) from the same file.
    ///
    /// The toolbox gives gear ratio 1 with `Jm` holding the *reflected* armature, so here
    /// `gear_ratio = 1` and `rotor_inertia` = 0.953, 2.193, 0.782, 0.106, 0.097, 0.020 kg·m²
    /// (kg for the boom). No friction, torque limits, brakes or backlash are known: those drive
    /// entries are ideal.
    ///
    /// Taken verbatim although doubtful: some centres of mass are larger than the arm
    /// (link 2 `y = −1.054 m`, link 3 `z = −6.447 m` on a 0.97 m boom, link 6 `z = 1.554 m`);
    /// they look like a unit slip in the toolbox's transcription of Paul's table. They are kept
    /// so that results compare with the toolbox; do not trust this model's dynamics for a real
    /// Stanford arm.
    pub fn stanford() -> Self {
        let inch = 0.0254;
        let row = |d: f64, a: f64, alpha: f64, theta: f64, kind: JointKind| DhLink {
            a,
            alpha,
            d,
            theta,
            kind,
        };
        let table = [
            row(0.412, 0.0, -FRAC_PI_2, 0.0, JointKind::Revolute),
            row(0.154, 0.0, FRAC_PI_2, 0.0, JointKind::Revolute),
            row(0.0, 0.0203, 0.0, -FRAC_PI_2, JointKind::Prismatic),
            row(0.0, 0.0, -FRAC_PI_2, 0.0, JointKind::Revolute),
            row(0.0, 0.0, FRAC_PI_2, 0.0, JointKind::Revolute),
            row(0.0, 0.0, 0.0, 0.0, JointKind::Revolute),
        ];
        let links = [
            Inertia::from_components(
                9.29,
                [0.0, 0.0175, -0.1105],
                [0.276, 0.255, 0.071, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                5.01,
                [0.0, -1.054, 0.0],
                [0.108, 0.018, 0.100, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(4.25, [0.0, 0.0, -6.447], [2.51, 2.51, 0.006, 0.0, 0.0, 0.0]),
            Inertia::from_components(
                1.08,
                [0.0, 0.092, -0.054],
                [0.002, 0.001, 0.001, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.630,
                [0.0, 0.566, 0.003],
                [0.003, 0.0004, 0.0, 0.0, 0.0, 0.0],
            ),
            Inertia::from_components(
                0.51,
                [0.0, 0.0, 1.554],
                [0.013, 0.013, 0.0003, 0.0, 0.0, 0.0],
            ),
        ];
        let ranges = [
            (-170.0 * DEG, 170.0 * DEG),
            (-170.0 * DEG, 170.0 * DEG),
            (12.0 * inch, 50.0 * inch),
            (-170.0 * DEG, 170.0 * DEG),
            (-90.0 * DEG, 90.0 * DEG),
            (-170.0 * DEG, 170.0 * DEG),
        ];
        let jm = [0.953, 2.193, 0.782, 0.106, 0.097, 0.020];
        let drives = std::array::from_fn::<_, 6, _>(|i| Drive {
            rotor_inertia: jm[i],
            ..Drive::ideal()
        });
        ArmModel::from_dh(
            "stanford",
            DhConvention::Standard,
            &table,
            &links,
            &ranges,
            &drives,
            Isometry3::identity(),
        )
        .expect("the built-in Stanford arm table is valid")
    }

    /// The arm of the paper: Scheinman's electric MIT-AI VICARM, as far as it can be
    /// reconstructed. No table of its geometry or mass properties was found (the 1974 MIT
    /// working paper "Kinematics of the MIT-AI-VICARM Manipulator" is not at hand), so this is a
    /// plausible arm of the kind the paper describes, every number chosen as said here:
    ///
    /// **Geometry.** "Typically eight sets of joint angles" give one hand pose, and the paper
    /// solves the arm "in two parts" (three arm joints, three hand joints): a PUMA-class 6R arm
    /// with a spherical wrist, which the closed-form IK handles. Standard DH rows
    /// `(d, a, α)`: (0, 0, +90°), (0, 0.3048, 0), (0, 0, −90°), (0.3048, 0, +90°), (0, 0, −90°),
    /// (0.0508, 0, 0). The upper arm and the forearm are 12 in (0.3048 m) each, "life size" and a
    /// two-foot (0.61 m) reach to the wrist centre; the flange is 2 in (0.0508 m) beyond it. No
    /// shoulder or elbow offsets (the PUMA's 0.15 m offset was Unimation's later layout): the
    /// simplest member of the class, which also has the shoulder singularity (wrist centre on
    /// axis 1). The shoulder is 0.3 m above the base (a table-top pedestal).
    ///
    /// **Ranges.** ±170° on joints 1, 4, 6; joint 2 −10°…190° and joint 3 −225°…45°, a PUMA-like
    /// envelope that lets the arm reach over and fold; joint 5 ±100° (as the PUMA).
    ///
    /// **Mass.** The upper arm is the paper's "two pound main-link housing", 0.907 kg; the
    /// forearm, carrying the wrist motors, 0.7 kg; the turret 1.5 kg; wrist links 0.2, 0.15 and
    /// 0.1 kg. Inertias are those of uniform cylinders (radius 0.04 m for the arm links, 0.06 m
    /// for the turret, 0.03 m for the wrist). The rated payload, "roughly one pound", 0.45 kg,
    /// is not attached (use [`ArmModel::set_payload`]).
    ///
    /// **Drives.** "Gear-driven", with "noticeable, though not serious, backlash": gear ratio 100
    /// (joints 1–3) and 50 (joints 4–6), backlash 0.3° at the link (joints 1–3) and 0.5° (wrist).
    /// Stall torques at the joint 12, 20, 12, 2, 2, 1 N·m: about twice the worst static load of
    /// the outstretched arm with its rated payload (shoulder ≈ 10 N·m, elbow ≈ 4 N·m), with
    /// torque constants 0.043 N·m/A (arm) and 0.025 N·m/A (wrist), small DC servo motors, and
    /// current limits set to give those stall torques. It "velocity-saturates at a relatively
    /// low velocity" from "current saturation, windage and friction": no-load speeds 1.5 rad/s
    /// (arm) and 3 rad/s (wrist); viscous friction (windage) that takes 20 % of the stall torque
    /// at the no-load speed; Coulomb friction 5 % of stall, breakaway 1.5× Coulomb (the paper
    /// notes stiction). Rotor inertias 15e-6 kg·m² (arm) and 3e-6 kg·m² (wrist). No brakes.
    ///
    /// The velocity noise the paper reports (up to 20 %, growing linearly with speed) is a
    /// property of its tachometers, so it belongs to the simulated sensors, not to this model.
    pub fn vicarm() -> Self {
        let l = 0.3048;
        let table = [
            (0.0, 0.0, FRAC_PI_2),
            (0.0, l, 0.0),
            (0.0, 0.0, -FRAC_PI_2),
            (l, 0.0, FRAC_PI_2),
            (0.0, 0.0, -FRAC_PI_2),
            (0.0508, 0.0, 0.0),
        ]
        .map(|(d, a, alpha)| DhLink {
            a,
            alpha,
            d,
            theta: 0.0,
            kind: JointKind::Revolute,
        });
        // Standard DH: link i's mass properties in frame i, at the link's far end.
        let links = [
            // Turret about the base vertical, which is frame 1's y axis (α1 = +90°).
            cylinder(1.5, 0.06, 0.15, 1, [0.0, -0.05, 0.0]),
            // Upper arm along x2, from the shoulder (x = −l) to the elbow (x = 0).
            cylinder(0.907, 0.04, l, 0, [-l / 2.0, 0.0, 0.0]),
            // Forearm along z3, from the elbow to the wrist centre (z = l); the wrist motors sit
            // near the elbow, so its centre of mass is at 0.4 l.
            cylinder(0.7, 0.04, l, 2, [0.0, 0.0, 0.4 * l]),
            cylinder(0.2, 0.03, 0.06, 1, [0.0, 0.0, 0.0]),
            cylinder(0.15, 0.03, 0.05, 2, [0.0, 0.0, 0.0]),
            cylinder(0.1, 0.03, 0.02, 2, [0.0, 0.0, -0.01]),
        ];
        let ranges = [
            (-170.0, 170.0),
            (-10.0, 190.0),
            (-225.0, 45.0),
            (-170.0, 170.0),
            (-100.0, 100.0),
            (-170.0, 170.0),
        ]
        .map(|(lo, hi)| (lo * DEG, hi * DEG));
        let stall = [12.0, 20.0, 12.0, 2.0, 2.0, 1.0];
        let mut drives = [Drive::ideal(); 6];
        for i in 0..6 {
            let arm = i < 3;
            let g = if arm { 100.0 } else { 50.0 };
            let kt = if arm { 0.043 } else { 0.025 };
            let no_load = if arm { 1.5 } else { 3.0 };
            let viscous_link = 0.2 * stall[i] / no_load;
            let coulomb_link = 0.05 * stall[i];
            drives[i] = Drive {
                gear_ratio: g,
                rotor_inertia: if arm { 15e-6 } else { 3e-6 },
                viscous: viscous_link / (g * g),
                coulomb_positive: coulomb_link / g,
                coulomb_negative: coulomb_link / g,
                stiction_positive: 1.5 * coulomb_link / g,
                stiction_negative: 1.5 * coulomb_link / g,
                torque_constant: kt,
                current_limit: stall[i] / (kt * g),
                no_load_speed: no_load,
                max_speed: f64::INFINITY,
                brake_torque: 0.0,
                backlash: if arm { 0.3 * DEG } else { 0.5 * DEG },
            };
        }
        ArmModel::from_dh(
            "vicarm",
            DhConvention::Standard,
            &table,
            &links,
            &ranges,
            &drives,
            Isometry3::translation(0.0, 0.0, 0.3),
        )
        .expect("the built-in VICARM table is valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn puma560_is_valid_and_has_the_toolbox_armature() {
        let m = ArmModel::puma560();
        assert_eq!(m.dof(), 6);
        let armature: Vec<f64> = m.joints().iter().map(|j| j.drive.armature()).collect();
        let expected = [0.7840, 2.3248, 0.5769, 0.1908, 0.1707, 0.1941];
        for (a, e) in armature.iter().zip(expected) {
            assert!((a - e).abs() < 1e-3, "{a} vs {e}");
        }
        assert!((m.joints()[1].drive.max_torque() - 186.4).abs() < 1e-9);
    }

    #[test]
    fn all_built_in_models_are_valid() {
        for m in [
            ArmModel::puma560(),
            ArmModel::puma560_modified(),
            ArmModel::stanford(),
            ArmModel::vicarm(),
        ] {
            m.validate().unwrap();
            assert_eq!(m.dof(), 6, "{}", m.name);
        }
    }

    #[test]
    fn vicarm_matches_its_documented_choices() {
        let m = ArmModel::vicarm();
        assert!((m.joints()[1].link.mass - 0.907).abs() < 1e-12);
        for (j, stall) in m.joints().iter().zip([12.0, 20.0, 12.0, 2.0, 2.0, 1.0]) {
            assert!((j.drive.max_torque() - stall).abs() < 1e-9);
            assert!(j.drive.backlash > 0.0);
            // Windage takes 20 % of stall at the no-load speed.
            assert!((j.drive.viscous_link() * j.drive.no_load_speed - 0.2 * stall).abs() < 1e-9);
        }
        // Reach to the wrist centre with the arm stretched straight up: 0.3 + 0.6096 m.
        let t = crate::arm::flange_pose(&m, &[0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0]).unwrap();
        assert!(
            (t.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 0.3 + 0.6096 + 0.0508)).norm()
                < 1e-12,
            "{t}"
        );
    }

    #[test]
    fn stanford_has_the_toolbox_armature_and_boom() {
        let m = ArmModel::stanford();
        assert_eq!(m.joints()[2].kind, JointKind::Prismatic);
        assert!((m.joints()[2].min_position - 0.3048).abs() < 1e-12);
        let arm: Vec<f64> = m.joints().iter().map(|j| j.drive.armature()).collect();
        assert_eq!(arm, vec![0.953, 2.193, 0.782, 0.106, 0.097, 0.020]);
    }
}
