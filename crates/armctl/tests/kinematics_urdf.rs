//! URDF loading: the test arm's forward kinematics against poses derived by hand, its mass
//! properties, the errors for URDFs the model cannot take, and published-style URDFs: fixed
//! frames kept by name, moving branches locked, frame poses, Jacobians and moves.

use armctl::arm::ik::{self, DlsOptions};
use armctl::arm::{
    flange_pose, frame_jacobian, frame_pose, ArmModel, IkError, JointKind, KinematicsError,
    ModelError, SphericalWristIk,
};
use armctl::control::{ControlError, Controller, ControllerConfig};
use armctl::nalgebra::{Isometry3, UnitQuaternion, Vector3};
use armctl::signals::Measurement;
use std::f64::consts::{FRAC_PI_2, PI};

const ARM6: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/arm6.urdf");

fn ry(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}
fn rx(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
}

fn assert_pose(t: &Isometry3<f64>, p: [f64; 3], r: UnitQuaternion<f64>) {
    let dp = (t.translation.vector - Vector3::from(p)).norm();
    let dr = t.rotation.angle_to(&r);
    assert!(
        dp < 1e-12 && dr < 1e-12,
        "got {t}, expected {p:?} {r}: {dp:e} {dr:e}"
    );
}

#[test]
fn arm6_forward_kinematics_matches_hand_derivation() {
    let m = ArmModel::from_urdf_file(ARM6).unwrap();
    assert_eq!(m.dof(), 6);
    assert_eq!(m.name, "arm6");
    // q = 0. Joint frames: J1 at (0, 0, 0.089); J2 = J1 + (0, 0.136, 0), turned Ry(π/2), which
    // maps (x, y, z) to (z, y, −x); J3 = J2 + Ry(π/2)(0, −0.12, 0.425) = (0.425, 0.016, 0.089);
    // J4 = J3 + Ry(π/2)(0, 0, 0.392) = (0.817, 0.016, 0.089), turned Ry(π); J5 = J4 + (0, 0.093, 0);
    // J6 = J5 + Ry(π)(0, 0, 0.095) = (0.817, 0.109, −0.006); tool0 = J6 + (0, 0.0823, 0), turned
    // Ry(π)·Rx(−π/2).
    let t = flange_pose(&m, &[0.0; 6]).unwrap();
    assert_pose(&t, [0.817, 0.1913, -0.006], ry(PI) * rx(-FRAC_PI_2));
    // Joint 1 by π/2 about base z: (x, y) → (−y, x).
    let t = flange_pose(&m, &[FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
    assert_pose(&t, [-0.1913, 0.817, -0.006], rz * ry(PI) * rx(-FRAC_PI_2));
    // Joint 2 by π/2 about base y through (0, 0.136, 0.089): the flange, at (0.817, 0.0553,
    // −0.095) from there, goes to (−0.095, 0.0553, −0.817) from there.
    let t = flange_pose(&m, &[0.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]).unwrap();
    assert_pose(
        &t,
        [-0.095, 0.1913, -0.728],
        ry(FRAC_PI_2) * ry(PI) * rx(-FRAC_PI_2),
    );
    // Joint 3 (axis −y) by π/2 through (0.425, 0.016, 0.089): Ry(−π/2) takes the flange's
    // (0.392, 0.1753, −0.095) from there to (0.095, 0.1753, 0.392).
    let t = flange_pose(&m, &[0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0]).unwrap();
    assert_pose(
        &t,
        [0.52, 0.1913, 0.481],
        ry(-FRAC_PI_2) * ry(PI) * rx(-FRAC_PI_2),
    );
}

#[test]
fn arm6_limits_drives_and_masses() {
    let m = ArmModel::from_urdf_file(ARM6).unwrap();
    let j = m.joints();
    assert_eq!(j[0].name, "shoulder_pan");
    assert!(j.iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!((j[2].min_position, j[2].max_position), (-3.05, 3.05));
    assert_eq!(
        (j[5].min_position, j[5].max_position),
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    assert_eq!(j[2].axis.into_inner(), -Vector3::y());
    assert_eq!(j[0].drive.max_torque(), 150.0);
    // URDF's velocity limit is the joint's rated speed; URDF has no motor model, so no back-EMF
    assert_eq!(
        (j[3].drive.max_speed, j[3].drive.no_load_speed),
        (3.2, f64::INFINITY)
    );
    assert_eq!(
        (j[0].drive.viscous_link(), j[0].drive.coulomb_link(true)),
        (0.5, 1.2)
    );
    // The fixed tool link's mass joins the last link.
    assert!((j[5].link.mass - (0.1879 + 0.5)).abs() < 1e-12);
    // Shoulder link: its inertial frame is turned by rpy (0.1, 0, 0.2): the tensor in the joint
    // frame is R I Rᵀ, with the same trace.
    let trace = 0.0102 + 0.0098 + 0.0066;
    assert!((j[0].link.inertia.trace() - trace).abs() < 1e-15);
    assert!(
        (j[0].link.inertia[(0, 0)] - 0.0102).abs() > 1e-6,
        "the rotation was not applied"
    );
    assert_eq!(j[0].link.com, Vector3::new(0.002, 0.01, -0.005));
    // Tool0's frame is 0.0823 m along wrist_3's y, turned Rx(−π/2), which takes its z onto
    // wrist_3's y: its centre of mass (0.01, 0, 0.04) is (0.01, 0.0823 + 0.04, 0) in wrist_3's frame.
    let c = (j[5].link.com * j[5].link.mass - Vector3::new(0.0, 0.06, 0.0) * 0.1879) / 0.5;
    assert!((c - Vector3::new(0.01, 0.1223, 0.0)).norm() < 1e-12, "{c}");
}

#[test]
fn arm6_is_not_closed_form_but_dls_solves_it() {
    let m = ArmModel::from_urdf_file(ARM6).unwrap();
    assert!(matches!(
        SphericalWristIk::new(&m),
        Err(IkError::NotApplicable(_))
    ));
    let q = [0.3, -0.5, 0.8, 0.2, -0.4, 1.0];
    let target = flange_pose(&m, &q).unwrap();
    let q0 = [0.4, -0.4, 0.7, 0.3, -0.3, 0.9];
    let mut out = [0.0; 6];
    ik::dls(&m, &target, &q0, &DlsOptions::default(), &mut out).unwrap();
    let t = flange_pose(&m, &out).unwrap();
    assert!((t.translation.vector - target.translation.vector).norm() < 1e-10);
}

fn urdf(joints: &str, extra_links: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  {extra_links}
  {joints}
</robot>"#
    )
}

fn urdf_error(xml: &str) -> (String, String) {
    match ArmModel::from_urdf_str(xml) {
        Err(ModelError::Urdf { element, reason }) => (element, reason),
        other => panic!("expected a URDF error, got {other:?}"),
    }
}

const J_AB: &str = r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

#[test]
fn a_minimal_arm_loads_and_a_link_without_inertial_is_massless() {
    let xml = urdf(J_AB, "");
    let m = ArmModel::from_urdf_str(&xml).unwrap();
    assert_eq!(m.dof(), 1);
    assert_eq!(m.joints()[0].link.mass, 1.0);
    let xml = urdf(
        &format!(
            "{J_AB}{}",
            r#"<joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="10" velocity="0.2"/></joint>"#
        ),
        r#"<link name="c"/>"#,
    );
    let m = ArmModel::from_urdf_str(&xml).unwrap();
    assert_eq!(m.joints()[1].kind, JointKind::Prismatic);
    assert_eq!(m.joints()[1].link.mass, 0.0);
    let t = flange_pose(&m, &[0.0, 0.3]).unwrap();
    assert!((t.translation.vector - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
}

#[test]
fn malformed_and_unsupported_urdfs_are_refused_by_name() {
    let (e, r) = urdf_error("<robot name='r'><link name='a'>");
    assert_eq!(e, "robot");
    assert!(r.contains("malformed"), "{r}");

    // Missing limits on a revolute joint.
    let (e, r) = urdf_error(&urdf(
        r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>"#,
        "",
    ));
    assert_eq!(e, "j1");
    assert!(r.contains("limit"), "{r}");

    // Floating and planar joints.
    for ty in ["floating", "planar"] {
        let (e, _) = urdf_error(&urdf(
            &format!(r#"<joint name="jf" type="{ty}"><parent link="a"/><child link="b"/></joint>"#),
            "",
        ));
        assert_eq!(e, "jf");
    }

    // Mimic joint.
    let mimic = r#"<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>"#;
    let (e, r) = urdf_error(&urdf(&format!("{J_AB}{mimic}"), r#"<link name="c"/>"#));
    assert_eq!(e, "j2");
    assert!(r.contains("mimic"));

    // A camera on a fixed joint beside the chain does not make the chain ambiguous: it loads
    // without a tip, the camera kept as a frame and its mass lumped.
    let branch = r#"<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="cam" type="fixed"><parent link="b"/><child link="camera"/><origin xyz="0.1 0 0"/></joint>"#;
    let links = r#"<link name="c"/><link name="camera"><inertial><mass value="0.2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>"#;
    let xml = urdf(&format!("{J_AB}{branch}"), links);
    let m = ArmModel::from_urdf_str(&xml).unwrap();
    assert_eq!(m.dof(), 2);
    assert_eq!(m.frame("camera").map(|f| f.joint), Some(Some(0)));
    // The camera hangs from b: its 0.2 kg joins joint 1's link, at x = 0.1.
    assert!((m.joints()[0].link.mass - 1.2).abs() < 1e-12);
    assert!((m.joints()[0].link.com.x - 0.2 * 0.1 / 1.2).abs() < 1e-12);
    assert_eq!(
        m,
        ArmModel::from_urdf_str_with_tip(&xml, Some("c")).unwrap()
    );
    assert!(ArmModel::from_urdf_str_with_tip(&xml, Some("nowhere")).is_err());

    // A joint naming a link that does not exist; a zero axis; a negative mass.
    let (e, _) = urdf_error(&urdf(
        r#"<joint name="jx" type="revolute"><parent link="a"/><child link="zz"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        "",
    ));
    assert_eq!(e, "jx");
    let (e, _) = urdf_error(&urdf(
        r#"<joint name="j0" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        "",
    ));
    assert_eq!(e, "j0");
    let neg = r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    let (e, _) = urdf_error(neg);
    assert_eq!(e, "b");
    // Only fixed joints: nothing moves.
    let (e, r) = urdf_error(&urdf(
        r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#,
        "",
    ));
    assert_eq!(e, "robot");
    assert!(r.contains("no moving joint"));
    // A missing file.
    assert!(matches!(
        ArmModel::from_urdf_file("/nonexistent.urdf"),
        Err(ModelError::Urdf { .. })
    ));
}

/// A published-style arm: a base frame beside the base link, two joints, then a `flange` and a
/// `tool0` on fixed joints, and a camera on the first link.
const PUBLISHED: &str = r#"<robot name="pub">
  <link name="base_link"/>
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="camera"/>
  <joint name="base_link-base" type="fixed"><parent link="base_link"/><child link="base"/><origin xyz="0 0 0" rpy="0 0 3.141592653589793"/></joint>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="2.5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="20" velocity="3"/></joint>
  <joint name="l1-camera" type="fixed"><parent link="l1"/><child link="camera"/><origin xyz="0.05 0 0.3"/></joint>
  <joint name="l2-flange" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0.4 0 0"/></joint>
  <joint name="flange-tool0" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 0.1" rpy="0 1.5707963267948966 0"/></joint>
</robot>"#;

/// Published URDFs end in fixed frames: the moving chain is unambiguous, so they load with no
/// tip named, the flange at the last leaf (tool0), every link kept as a frame by name. Poses by
/// hand: at q = (π/2, −π/2) joint 1 turns the arm to face +y and joint 2 (about y, at height
/// 0.5) points link 2 straight up, so the flange origin is 0.4 above it and tool0 0.1 further
/// along the flange's z, which now points along −y (catches frames put on the wrong body,
/// placements composed in the wrong order, and a flange left at the last link).
#[test]
fn a_published_urdf_loads_with_its_frames() {
    let m = ArmModel::from_urdf_str(PUBLISHED).unwrap();
    assert_eq!(m.dof(), 2);
    assert!(m.locked_joints().is_empty());
    for name in ["base_link", "base", "l1", "l2", "flange", "tool0", "camera"] {
        assert!(m.frame(name).is_some(), "frame {name} kept");
    }
    assert_eq!(m.frame("base").unwrap().joint, None);
    assert_eq!(m.frame("camera").unwrap().joint, Some(0));
    assert_eq!(m.frame("tool0").unwrap().joint, Some(1));
    let q = [FRAC_PI_2, -FRAC_PI_2];
    // link 2's x axis: Rz(π/2)·Ry(−π/2)·x = Rz(π/2)·(0, 0, 1) = z: straight up from (0, 0, 0.5)
    let flange = frame_pose(&m, &q, "flange").unwrap();
    assert!(
        (flange.translation.vector - Vector3::new(0.0, 0.0, 0.9)).norm() < 1e-12,
        "{flange}"
    );
    // the flange's z: Rz(π/2)·Ry(−π/2)·z = Rz(π/2)·(−1, 0, 0) = (0, −1, 0)
    let tool0 = frame_pose(&m, &q, "tool0").unwrap();
    assert!(
        (tool0.translation.vector - Vector3::new(0.0, -0.1, 0.9)).norm() < 1e-12,
        "{tool0}"
    );
    // the model's flange is tool0
    assert!(
        (flange_pose(&m, &q).unwrap().to_homogeneous() - tool0.to_homogeneous())
            .abs()
            .max()
            < 1e-12
    );
    assert!(
        (frame_pose(&m, &q, "flange").unwrap().translation.vector - flange.translation.vector)
            .norm()
            < 1e-15
    );
    // the camera turns with joint 1 only: (0.05, 0, 0.3) turned by π/2 about z
    let cam = frame_pose(&m, &q, "camera").unwrap();
    assert!(
        (cam.translation.vector - Vector3::new(0.0, 0.05, 0.3)).norm() < 1e-12,
        "{cam}"
    );
    let base = frame_pose(&m, &q, "base").unwrap();
    assert!((base.rotation.angle() - PI).abs() < 1e-12);
    match frame_pose(&m, &q, "gripper") {
        Err(KinematicsError::UnknownFrame { name, known }) => {
            assert!(name == "gripper" && known.contains("tool0"), "{known}")
        }
        other => panic!("{other:?}"),
    }
    // URDF limits are the controller's defaults: velocity, effort, range
    let ctl = Controller::new(m.clone(), ControllerConfig::paper()).unwrap();
    assert_eq!(ctl.max_velocity(), &[2.5, 3.0]);
    assert_eq!(ctl.max_torque(), &[40.0, 20.0]);
    assert_eq!(
        (m.joints()[1].min_position, m.joints()[1].max_position),
        (-2.0, 2.0)
    );
}

/// A frame's Jacobian is the derivative of its pose: each column against central differences
/// of `frame_pose` (position, and the rotation's axis-angle for the angular rows); a frame on
/// joint 0 has a zero column for joint 1 (catches a column built at the flange instead of the
/// frame, and joints after the carrier counted).
#[test]
fn frame_jacobians_are_the_derivative_of_frame_poses() {
    let m = ArmModel::from_urdf_str(PUBLISHED).unwrap();
    let q = [0.3, -0.7];
    for name in ["camera", "tool0", "l2", "base"] {
        let j = frame_jacobian(&m, &q, name).unwrap();
        for c in 0..2 {
            let h = 1e-6;
            let (mut qp, mut qm) = (q, q);
            qp[c] += h;
            qm[c] -= h;
            let (tp, tm) = (
                frame_pose(&m, &qp, name).unwrap(),
                frame_pose(&m, &qm, name).unwrap(),
            );
            let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (j[(r, c)] - v[r]).abs() < 1e-8,
                    "{name} col {c} row {r}: {} vs {}",
                    j[(r, c)],
                    v[r]
                );
                assert!(
                    (j[(r + 3, c)] - w[r]).abs() < 1e-8,
                    "{name} col {c} row {}: {} vs {}",
                    r + 3,
                    j[(r + 3, c)],
                    w[r]
                );
            }
        }
    }
    let cam = frame_jacobian(&m, &q, "camera").unwrap();
    assert!(cam.column(1).iter().all(|v| *v == 0.0));
}

/// A gripper's two finger joints branch off the last link: without a tip the error names the
/// branch; naming the tip loads the arm with the fingers locked at zero, their masses lumped
/// into the last link and their links kept as frames (catches fingers taken into the chain,
/// their mass dropped, and a branch loaded silently).
#[test]
fn a_moving_branch_needs_a_tip_and_is_locked() {
    let fingers = r#"
  <link name="finger_l"><inertial><origin xyz="0 0.02 0"/><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="finger_r"><inertial><origin xyz="0 -0.02 0"/><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="finger_l_joint" type="prismatic"><parent link="tool0"/><child link="finger_l"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <joint name="finger_r_joint" type="prismatic"><parent link="tool0"/><child link="finger_r"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
</robot>"#;
    let xml = PUBLISHED.replace("</robot>", fingers);
    match ArmModel::from_urdf_str(&xml) {
        Err(ModelError::Urdf { element, reason }) => {
            assert_eq!(element, "robot");
            assert!(
                reason.contains("tool0")
                    && reason.contains("finger_l_joint")
                    && reason.contains("tip"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    let m = ArmModel::from_urdf_str_with_tip(&xml, Some("tool0")).unwrap();
    assert_eq!(m.dof(), 2);
    assert_eq!(
        m.locked_joints(),
        &["finger_l_joint".to_string(), "finger_r_joint".to_string()]
    );
    let plain = ArmModel::from_urdf_str(PUBLISHED).unwrap();
    assert!((m.joints()[1].link.mass - (plain.joints()[1].link.mass + 0.2)).abs() < 1e-12);
    assert_eq!(m.frame("finger_l").unwrap().joint, Some(1));
    // and a finger named as the tip is a chain of its own (3 joints)
    let f = ArmModel::from_urdf_str_with_tip(&xml, Some("finger_l")).unwrap();
    assert_eq!(f.dof(), 3);
    assert_eq!(f.locked_joints(), &["finger_r_joint".to_string()]);
}

/// The controller moves a named frame: a pose asked for tool0 is reached by the flange pose
/// that puts tool0 there; frames not on the last link, and unknown ones, are refused by name.
#[test]
fn the_controller_moves_a_named_frame() {
    let m = ArmModel::from_urdf_str(PUBLISHED).unwrap();
    let mut ctl = Controller::new(m.clone(), ControllerConfig::paper()).unwrap();
    ctl.update(
        0.0,
        &Measurement::new(0.0, &[0.1, -0.2], &[0.0, 0.0]).unwrap(),
    )
    .unwrap();
    let goal_q = [0.6, -0.9];
    let goal = frame_pose(&m, &goal_q, "l2").unwrap();
    let accepted = ctl.move_to_frame_pose(&goal, "l2").unwrap();
    let end = [
        accepted.trajectory.final_position(0),
        accepted.trajectory.final_position(1),
    ];
    let reached = frame_pose(&m, &end, "l2").unwrap();
    assert!(
        (reached.translation.vector - goal.translation.vector).norm() < 1e-6,
        "{reached} vs {goal}"
    );
    for bad in ["camera", "base", "nowhere"] {
        match ctl.move_to_frame_pose(&goal, bad) {
            Err(ControlError::Frame { frame, .. }) => assert_eq!(frame, bad),
            other => panic!("{bad}: {other:?}"),
        }
    }
}
