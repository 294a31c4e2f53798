//! Writing an [`ArmModel`] as URDF: the arm's description for viewers (Foxglove's URDF layer,
//! RViz) and for any tool that reads URDF.
//!
//! The chain becomes links named [`BASE_LINK`] (the base frame), [`link_name`]`(i)` (the moving
//! frame of joint `i`, 0-based as the run logs number joints) and [`FLANGE_LINK`] (the flange,
//! fixed to the last link). Each model joint is a URDF joint from the previous link to its own:
//! its placement as `<origin xyz rpy>`, its axis, its kind (`revolute`; `continuous` where the
//! range is unbounded; `prismatic`), its range as `<limit lower upper>`, the drive's stall torque
//! (force) as `effort` (N·m, N) and the speed limit a controller takes by default
//! ([`Drive::default_speed_limit`](super::Drive::default_speed_limit)) as `velocity` (rad/s,
//! m/s; 0 where there is no limit), its link-side viscous and Coulomb friction as `<dynamics damping friction>`. Each
//! link carries its mass properties (`<inertial>`, about the centre of mass) and simple visual
//! geometry: a cylinder along the joint's axis at its origin, and a cylinder from there to the
//! next joint's origin (or the flange). [`ArmModel::from_urdf_str`] reads the text back to a
//! model with the same kinematics, masses and limits. The model's other named frames
//! ([`ArmModel::frames`]) are not written.

use super::mjcf::escape;
use super::model::{ArmModel, JointKind};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use std::fmt::Write;

/// Name of the base link (the base frame).
pub const BASE_LINK: &str = "base";

/// Name of the flange link, fixed to the last joint's link at [`ArmModel::flange`].
pub const FLANGE_LINK: &str = "flange";

/// Name of the link joint `joint` (0-based) moves: `link_0`, `link_1`, ...
pub fn link_name(joint: usize) -> String {
    format!("link_{joint}")
}

/// Roll, pitch, yaw (rad) of `r` as URDF defines them (`Rz(yaw)·Ry(pitch)·Rx(roll)`), to
/// full precision everywhere: the yaw first, then pitch and roll from `Rz(−yaw)·r =
/// Ry(pitch)·Rx(roll)`, whose entries they are read from are all of order 1, even at a pitch of
/// ±π/2 (where DH arms' joints often sit, and where an `asin` of the pitch or an `atan2` of the
/// vanishing entries of `r` itself would lose half the digits).
fn rpy(r: &UnitQuaternion<f64>) -> [f64; 3] {
    let m = *r.to_rotation_matrix().matrix();
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    let (s, c) = yaw.sin_cos();
    let cos_pitch = c * m[(0, 0)] + s * m[(1, 0)];
    let (cos_roll, sin_roll) = (c * m[(1, 1)] - s * m[(0, 1)], s * m[(0, 2)] - c * m[(1, 2)]);
    [sin_roll.atan2(cos_roll), (-m[(2, 0)]).atan2(cos_pitch), yaw]
}

/// A number as URDF text: the shortest that reads back to the same bits, with an exponent
/// where it is very small or large (`1e-18`, not eighteen zeros), and no negative zero.
struct N(f64);

impl std::fmt::Display for N {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.0 + 0.0)
    }
}

/// A finite number, or 0 (URDF's "no limit") for an infinite one.
fn limit(v: f64) -> N {
    N(if v.is_finite() { v } else { 0.0 })
}

fn origin(out: &mut String, indent: &str, pose: &Isometry3<f64>) {
    let t = pose.translation.vector;
    let [r, p, y] = rpy(&pose.rotation);
    let _ = writeln!(
        out,
        "{indent}<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
        N(t.x),
        N(t.y),
        N(t.z),
        N(r),
        N(p),
        N(y)
    );
}

/// A cylinder of `radius` (m) whose axis runs from `from` to `to` (m, in the link's frame);
/// nothing where the two are closer than `radius`.
fn segment(out: &mut String, from: &Vector3<f64>, to: &Vector3<f64>, radius: f64) {
    let d = to - from;
    let length = d.norm();
    if length < radius {
        return;
    }
    cylinder(out, &((from + to) / 2.0), &d, radius, length);
}

/// A cylinder centred at `centre` with its axis along `direction` (not zero).
fn cylinder(
    out: &mut String,
    centre: &Vector3<f64>,
    direction: &Vector3<f64>,
    radius: f64,
    length: f64,
) {
    let z = Vector3::z();
    let rotation = UnitQuaternion::rotation_between(&z, direction).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    out.push_str("    <visual>\n");
    origin(
        out,
        "      ",
        &Isometry3::from_parts((*centre).into(), rotation),
    );
    let _ = writeln!(
        out,
        "      <geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry>",
        N(radius),
        N(length)
    );
    out.push_str("    </visual>\n");
}

/// The URDF text of `model` (see the [module doc](self)): links [`BASE_LINK`],
/// `link_0` ... `link_{n-1}`, [`FLANGE_LINK`]; the robot named as the model.
pub fn to_urdf(model: &ArmModel) -> String {
    let joints = model.joints();
    let n = joints.len();
    // where each body's segment ends, in its own frame: the next joint's origin (the flange's
    // for the last link)
    let next_origin = |body: usize| -> Vector3<f64> {
        if body < n {
            joints[body].placement.translation.vector
        } else {
            model.flange().translation.vector
        }
    };
    let reach: f64 = (0..=n).map(|b| next_origin(b).norm()).sum();
    let radius = (reach * 0.03).clamp(0.005, 0.05);
    let mut out = String::with_capacity(1024 + 1536 * n);
    out.push_str("<?xml version=\"1.0\"?>\n");
    let _ = writeln!(
        out,
        "<!-- The arm model \"{}\" as armctl writes it: SI units (m, rad, kg). -->",
        escape(&model.name).replace("--", "- -")
    );
    let _ = writeln!(out, "<robot name=\"{}\">", escape(&model.name));
    // the base: a plate under the origin, and the column up to joint 0
    let _ = writeln!(out, "  <link name=\"{BASE_LINK}\">");
    cylinder(
        &mut out,
        &Vector3::new(0.0, 0.0, -radius / 2.0),
        &Vector3::z(),
        radius * 2.0,
        radius,
    );
    segment(&mut out, &Vector3::zeros(), &next_origin(0), radius);
    out.push_str("  </link>\n");
    for (i, j) in joints.iter().enumerate() {
        let parent = if i == 0 {
            BASE_LINK.to_string()
        } else {
            link_name(i - 1)
        };
        let child = link_name(i);
        let kind = match j.kind {
            JointKind::Prismatic => "prismatic",
            JointKind::Revolute if j.min_position.is_infinite() && j.max_position.is_infinite() => {
                "continuous"
            }
            JointKind::Revolute => "revolute",
        };
        let _ = writeln!(
            out,
            "  <joint name=\"{}\" type=\"{kind}\">",
            escape(&j.name)
        );
        let _ = writeln!(
            out,
            "    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>"
        );
        origin(&mut out, "    ", &j.placement);
        let a = j.axis.into_inner();
        let _ = writeln!(out, "    <axis xyz=\"{} {} {}\"/>", N(a.x), N(a.y), N(a.z));
        let (effort, velocity) = (
            limit(j.drive.max_torque()),
            limit(j.drive.default_speed_limit()),
        );
        if kind == "continuous" {
            let _ = writeln!(
                out,
                "    <limit effort=\"{effort}\" velocity=\"{velocity}\"/>"
            );
        } else {
            let _ = writeln!(out, "    <limit lower=\"{}\" upper=\"{}\" effort=\"{effort}\" velocity=\"{velocity}\"/>", N(j.min_position), N(j.max_position));
        }
        let _ = writeln!(
            out,
            "    <dynamics damping=\"{}\" friction=\"{}\"/>",
            limit(j.drive.viscous_link()),
            limit(j.drive.coulomb_link(true))
        );
        out.push_str("  </joint>\n");
        let _ = writeln!(out, "  <link name=\"{child}\">");
        let b = &j.link;
        let m = &b.inertia;
        out.push_str("    <inertial>\n");
        let _ = writeln!(
            out,
            "      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>",
            N(b.com.x),
            N(b.com.y),
            N(b.com.z)
        );
        let _ = writeln!(out, "      <mass value=\"{}\"/>", N(b.mass));
        let _ = writeln!(
            out,
            "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
            N(m[(0, 0)]),
            N(m[(0, 1)]),
            N(m[(0, 2)]),
            N(m[(1, 1)]),
            N(m[(1, 2)]),
            N(m[(2, 2)])
        );
        out.push_str("    </inertial>\n");
        // the joint's hub, along its axis, then the link to the next joint
        cylinder(&mut out, &Vector3::zeros(), &a, radius * 1.25, radius * 2.5);
        segment(&mut out, &Vector3::zeros(), &next_origin(i + 1), radius);
        out.push_str("  </link>\n");
    }
    let _ = writeln!(out, "  <joint name=\"{FLANGE_LINK}_fixed\" type=\"fixed\">");
    let _ = writeln!(
        out,
        "    <parent link=\"{}\"/>\n    <child link=\"{FLANGE_LINK}\"/>",
        link_name(n - 1)
    );
    origin(&mut out, "    ", model.flange());
    out.push_str("  </joint>\n");
    let _ = writeln!(out, "  <link name=\"{FLANGE_LINK}\">");
    cylinder(
        &mut out,
        &Vector3::new(0.0, 0.0, -radius / 4.0),
        &Vector3::z(),
        radius,
        radius / 2.0,
    );
    out.push_str("  </link>\n</robot>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::kinematics::{flange_pose, link_poses};
    use crate::MAX_DOF;

    /// A small deterministic generator (xorshift), for joint positions within each range.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A model whose placements turn about every axis (pitch ±π/2 included), with a prismatic
    /// joint, an unbounded joint and a tilted flange: what the built-in DH arms do not exercise.
    fn twisted() -> ArmModel {
        use crate::arm::{Drive, Inertia, Joint};
        use nalgebra::{Translation3, Unit};
        let pose = |x: f64, y: f64, z: f64, r: f64, p: f64, w: f64| {
            Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(r, p, w),
            )
        };
        let joint = |name: &str,
                     kind: JointKind,
                     placement: Isometry3<f64>,
                     axis: Vector3<f64>,
                     lo: f64,
                     hi: f64| Joint {
            name: name.into(),
            kind,
            placement,
            axis: Unit::new_normalize(axis),
            link: Inertia::from_components(
                1.5,
                [0.01, -0.02, 0.1],
                [0.02, 0.025, 0.015, 0.001, -0.002, 0.0005],
            ),
            min_position: lo,
            max_position: hi,
            drive: Drive::ideal(),
        };
        let joints = vec![
            joint(
                "waist <&>",
                JointKind::Revolute,
                pose(0.0, 0.0, 0.3, 0.0, 0.0, 0.4),
                Vector3::z(),
                -3.0,
                3.0,
            ),
            joint(
                "shoulder",
                JointKind::Revolute,
                pose(0.05, 0.1, 0.2, 0.3, std::f64::consts::FRAC_PI_2, -0.7),
                Vector3::new(0.2, 1.0, -0.1),
                -2.0,
                2.5,
            ),
            joint(
                "slide",
                JointKind::Prismatic,
                pose(0.4, 0.0, 0.0, -std::f64::consts::FRAC_PI_2, 0.2, 0.0),
                Vector3::new(1.0, 0.0, 0.3),
                -0.1,
                0.3,
            ),
            joint(
                "wrist",
                JointKind::Revolute,
                pose(0.0, -0.2, 0.1, 1.0, -std::f64::consts::FRAC_PI_2, 2.0),
                Vector3::x(),
                f64::NEG_INFINITY,
                f64::INFINITY,
            ),
        ];
        ArmModel::new(
            "twisted",
            joints,
            pose(0.0, 0.0, 0.08, 0.5, -0.4, 3.0),
            ArmModel::GRAVITY,
        )
        .unwrap()
    }

    /// The URDF read back by armctl's own reader has the same joints (kinds, ranges, torque and
    /// speed limits, masses) and
    /// the same forward kinematics, link by link and at the flange, at random positions (catches
    /// a wrong origin, rpy order or precision, axis, joint order or flange offset).
    #[test]
    fn the_urdf_reads_back_to_the_same_kinematics() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for model in [
            ArmModel::vicarm(),
            ArmModel::puma560(),
            ArmModel::stanford(),
            twisted(),
        ] {
            let text = to_urdf(&model);
            let back = ArmModel::from_urdf_str(&text)
                .unwrap_or_else(|e| panic!("{}: {e}\n{text}", model.name));
            assert_eq!(back.name, model.name);
            assert_eq!(back.dof(), model.dof());
            for (a, b) in model.joints().iter().zip(back.joints()) {
                assert_eq!((a.name.as_str(), a.kind), (b.name.as_str(), b.kind));
                assert_eq!(
                    (a.min_position, a.max_position),
                    (b.min_position, b.max_position),
                    "{}",
                    a.name
                );
                assert_eq!(
                    (a.drive.max_torque(), a.drive.default_speed_limit()),
                    (b.drive.max_torque(), b.drive.max_speed),
                    "{}",
                    a.name
                );
                assert!(
                    (a.link.mass - b.link.mass).abs() < 1e-12
                        && (a.link.com - b.link.com).norm() < 1e-12
                        && (a.link.inertia - b.link.inertia).norm() < 1e-12,
                    "{}",
                    a.name
                );
            }
            let names: Vec<&str> = back.frames().iter().map(|f| f.name.as_str()).collect();
            let mut want = vec![BASE_LINK.to_string()];
            want.extend((0..model.dof()).map(link_name));
            want.push(FLANGE_LINK.into());
            assert_eq!(names, want, "{}", model.name);
            let (mut pa, mut pb) = (
                [Isometry3::identity(); MAX_DOF],
                [Isometry3::identity(); MAX_DOF],
            );
            for _ in 0..200 {
                let q: Vec<f64> = model
                    .joints()
                    .iter()
                    .map(|j| {
                        let (lo, hi) = (j.min_position.max(-4.0), j.max_position.min(4.0));
                        lo + (hi - lo) * rng.uniform()
                    })
                    .collect();
                let fa = link_poses(&model, &q, &mut pa).unwrap();
                let fb = link_poses(&back, &q, &mut pb).unwrap();
                for (a, b) in pa[..model.dof()]
                    .iter()
                    .chain([&fa])
                    .zip(pb[..model.dof()].iter().chain([&fb]))
                {
                    assert!(
                        (a.translation.vector - b.translation.vector).norm() < 1e-9,
                        "{}: {a} vs {b} at {q:?}",
                        model.name
                    );
                    assert!(
                        (a.rotation.to_rotation_matrix().matrix()
                            - b.rotation.to_rotation_matrix().matrix())
                        .norm()
                            < 1e-9,
                        "{}: {a} vs {b} at {q:?}",
                        model.name
                    );
                }
                assert!(
                    (flange_pose(&back, &q).unwrap().translation.vector - fa.translation.vector)
                        .norm()
                        < 1e-9
                );
            }
        }
    }

    /// Roll, pitch, yaw read back to the rotation, at and near the pitch of ±π/2 too (catches
    /// an `asin` pitch, which loses half the digits there, and a wrong gimbal-lock branch).
    #[test]
    fn rpy_round_trips_everywhere() {
        let mut rng = Rng(12345);
        let h = std::f64::consts::FRAC_PI_2;
        for k in 0..2000 {
            let p = match k % 4 {
                0 => h,
                1 => -h,
                2 => h - 1e-9 * rng.uniform(),
                _ => (rng.uniform() - 0.5) * 2.0 * h,
            };
            let r = UnitQuaternion::from_euler_angles(
                (rng.uniform() - 0.5) * 6.0,
                p,
                (rng.uniform() - 0.5) * 6.0,
            );
            let [a, b, c] = rpy(&r);
            let back = UnitQuaternion::from_euler_angles(a, b, c);
            assert!(
                (back.to_rotation_matrix().matrix() - r.to_rotation_matrix().matrix()).norm()
                    < 1e-14,
                "{r:?}: {a} {b} {c}"
            );
        }
    }
}
