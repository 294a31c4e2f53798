//! URDF loading: the test arm's forward kinematics against poses derived by hand, its mass
//! properties, and the errors for URDFs the model cannot take.

use armctl::arm::ik::{self, DlsOptions};
use armctl::arm::{flange_pose, ArmModel, IkError, JointKind, ModelError, SphericalWristIk};
use armctl::nalgebra::{Isometry3, UnitQuaternion, Vector3};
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
    assert!(dp < 1e-12 && dr < 1e-12, "got {t}, expected {p:?} {r}: {dp:e} {dr:e}");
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
    assert_pose(&t, [-0.095, 0.1913, -0.728], ry(FRAC_PI_2) * ry(PI) * rx(-FRAC_PI_2));
    // Joint 3 (axis −y) by π/2 through (0.425, 0.016, 0.089): Ry(−π/2) takes the flange's
    // (0.392, 0.1753, −0.095) from there to (0.095, 0.1753, 0.392).
    let t = flange_pose(&m, &[0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0]).unwrap();
    assert_pose(&t, [0.52, 0.1913, 0.481], ry(-FRAC_PI_2) * ry(PI) * rx(-FRAC_PI_2));
}

#[test]
fn arm6_limits_drives_and_masses() {
    let m = ArmModel::from_urdf_file(ARM6).unwrap();
    let j = m.joints();
    assert_eq!(j[0].name, "shoulder_pan");
    assert!(j.iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!((j[2].min_position, j[2].max_position), (-3.05, 3.05));
    assert_eq!((j[5].min_position, j[5].max_position), (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(j[2].axis.into_inner(), -Vector3::y());
    assert_eq!(j[0].drive.max_torque(), 150.0);
    assert_eq!(j[3].drive.no_load_speed, 3.2);
    assert_eq!((j[0].drive.viscous_link(), j[0].drive.coulomb_link(true)), (0.5, 1.2));
    // The fixed tool link's mass joins the last link.
    assert!((j[5].link.mass - (0.1879 + 0.5)).abs() < 1e-12);
    // Shoulder link: its inertial frame is turned by rpy (0.1, 0, 0.2): the tensor in the joint
    // frame is R I Rᵀ, with the same trace.
    let trace = 0.0102 + 0.0098 + 0.0066;
    assert!((j[0].link.inertia.trace() - trace).abs() < 1e-15);
    assert!((j[0].link.inertia[(0, 0)] - 0.0102).abs() > 1e-6, "the rotation was not applied");
    assert_eq!(j[0].link.com, Vector3::new(0.002, 0.01, -0.005));
    // Tool0's frame is 0.0823 m along wrist_3's y, turned Rx(−π/2), which takes its z onto
    // wrist_3's y: its centre of mass (0.01, 0, 0.04) is (0.01, 0.0823 + 0.04, 0) in wrist_3's frame.
    let c = (j[5].link.com * j[5].link.mass - Vector3::new(0.0, 0.06, 0.0) * 0.1879) / 0.5;
    assert!((c - Vector3::new(0.01, 0.1223, 0.0)).norm() < 1e-12, "{c}");
}

#[test]
fn arm6_is_not_closed_form_but_dls_solves_it() {
    let m = ArmModel::from_urdf_file(ARM6).unwrap();
    assert!(matches!(SphericalWristIk::new(&m), Err(IkError::NotApplicable(_))));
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
        &format!("{J_AB}{}", r#"<joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="10" velocity="0.2"/></joint>"#),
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
    let (e, r) = urdf_error(&urdf(r#"<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>"#, ""));
    assert_eq!(e, "j1");
    assert!(r.contains("limit"), "{r}");

    // Floating and planar joints.
    for ty in ["floating", "planar"] {
        let (e, _) = urdf_error(&urdf(&format!(r#"<joint name="jf" type="{ty}"><parent link="a"/><child link="b"/></joint>"#), ""));
        assert_eq!(e, "jf");
    }

    // Mimic joint.
    let mimic = r#"<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>"#;
    let (e, r) = urdf_error(&urdf(&format!("{J_AB}{mimic}"), r#"<link name="c"/>"#));
    assert_eq!(e, "j2");
    assert!(r.contains("mimic"));

    // A branching tree without a tip, then with one.
    let branch = r#"<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="cam" type="fixed"><parent link="b"/><child link="camera"/><origin xyz="0.1 0 0"/></joint>"#;
    let links = r#"<link name="c"/><link name="camera"><inertial><mass value="0.2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>"#;
    let xml = urdf(&format!("{J_AB}{branch}"), links);
    let (e, r) = urdf_error(&xml);
    assert_eq!(e, "robot");
    assert!(r.contains("camera") && r.contains("tip"), "{r}");
    let m = ArmModel::from_urdf_str_with_tip(&xml, Some("c")).unwrap();
    assert_eq!(m.dof(), 2);
    // The camera hangs from b: its 0.2 kg joins joint 1's link, at x = 0.1.
    assert!((m.joints()[0].link.mass - 1.2).abs() < 1e-12);
    assert!((m.joints()[0].link.com.x - 0.2 * 0.1 / 1.2).abs() < 1e-12);
    assert!(ArmModel::from_urdf_str_with_tip(&xml, Some("nowhere")).is_err());

    // A joint naming a link that does not exist; a zero axis; a negative mass.
    let (e, _) = urdf_error(&urdf(r#"<joint name="jx" type="revolute"><parent link="a"/><child link="zz"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#, ""));
    assert_eq!(e, "jx");
    let (e, _) = urdf_error(&urdf(r#"<joint name="j0" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#, ""));
    assert_eq!(e, "j0");
    let neg = r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    let (e, _) = urdf_error(neg);
    assert_eq!(e, "b");
    // Only fixed joints: nothing moves.
    let (e, r) = urdf_error(&urdf(r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#, ""));
    assert_eq!(e, "robot");
    assert!(r.contains("no moving joint"));
    // A missing file.
    assert!(matches!(ArmModel::from_urdf_file("/nonexistent.urdf"), Err(ModelError::Urdf { .. })));
}
