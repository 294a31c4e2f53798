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
        .map(|(d, a, alpha)| DhLink { a, alpha, d, theta: 0.0, kind: JointKind::Revolute });
        let links = [
            Inertia::from_components(0.0, [0.0, 0.0, 0.0], [0.0, 0.35, 0.0, 0.0, 0.0, 0.0]),
            Inertia::from_components(17.4, [-0.3638, 0.006, 0.2275], [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]),
            Inertia::from_components(4.8, [-0.0203, -0.0141, 0.070], [0.066, 0.086, 0.0125, 0.0, 0.0, 0.0]),
            Inertia::from_components(0.82, [0.0, 0.019, 0.0], [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0]),
            Inertia::from_components(0.34, [0.0, 0.0, 0.0], [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0]),
            Inertia::from_components(0.09, [0.0, 0.0, 0.032], [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0]),
        ];
        let ranges = [(-160.0, 160.0), (-45.0, 225.0), (-225.0, 45.0), (-110.0, 170.0), (-100.0, 100.0), (-266.0, 266.0)]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn puma560_is_valid_and_has_the_toolbox_armature() {
        let m = ArmModel::puma560();
        assert_eq!(m.dof(), 6);
        let armature: Vec<f64> = m.joints.iter().map(|j| j.drive.armature()).collect();
        let expected = [0.7840, 2.3248, 0.5769, 0.1908, 0.1707, 0.1941];
        for (a, e) in armature.iter().zip(expected) {
            assert!((a - e).abs() < 1e-3, "{a} vs {e}");
        }
        assert!((m.joints[1].drive.max_torque() - 186.4).abs() < 1e-9);
    }
}
