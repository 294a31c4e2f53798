use super::*;
use crate::arm::{Drive, Joint};

#[test]
fn numbers_read_back_to_the_same_double() {
    for v in [
        0.0,
        1.0,
        -0.3048,
        1e-14,
        6.123233995736766e-17,
        186.4,
        1e300,
        -2.5e-5,
        0.1 + 0.2,
    ] {
        let s = num(v);
        assert_eq!(
            s.parse::<f64>().unwrap().to_bits(),
            v.to_bits(),
            "{v} as {s}"
        );
    }
    assert_eq!(num(1e-14), "1e-14");
    assert_eq!(num(0.35), "0.35");
}

#[test]
fn settle_meets_the_triangle_inequality_in_floating_point() {
    let mut m = [0.001 * (1.0 - 1e-16), 0.001, 0.002];
    settle(&mut m, 0.0);
    assert!(m[0] + m[1] >= m[2]);
    let mut m = [0.0, 0.0, 0.35];
    let added = settle(&mut m, MIN_INERTIA);
    assert!(
        m[0] + m[1] >= m[2] && m.iter().all(|v| *v >= MIN_INERTIA),
        "{m:?}"
    );
    assert!((added - 0.35).abs() < 1e-12, "{added}");
}

#[test]
fn principal_axes_rebuild_the_inertia() {
    let i = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25);
    let (m, r) = principal(&i);
    assert!(m[0] <= m[1] && m[1] <= m[2]);
    assert!(r.matrix().determinant() > 0.0);
    let back = r.matrix() * Matrix3::from_diagonal(&Vector3::from(m)) * r.matrix().transpose();
    assert!((back - i).abs().max() < 1e-15, "{back}");
}

#[test]
fn first_links_get_exact_replacements_and_a_general_link_is_refused() {
    // PUMA 560 link 1: massless, inertia about its axis only; turns about one line.
    let puma = ArmModel::puma560();
    let m = motions(&puma);
    assert!(matches!(m[0], Motion::OneDirection { on_line: true, .. }));
    assert_eq!(m[1], Motion::General);
    let b = mujoco_body(&puma.joints()[0].link, m[0], true, false, Some(0), "joint1").unwrap();
    assert_eq!(b.moments, [0.35; 3]);
    assert_eq!(b.mass, MIN_MASS);
    assert_eq!(b.com, Vector3::zeros());
    assert_eq!(b.notes.len(), 2);
    // PUMA 560 link 3: (0.066, 0.086, 0.0125) breaks A + B ≥ C by 0.0075.
    match to_mjcf(&puma, None) {
        Err(MjcfError::Unrepresentable {
            joint: Some(2),
            deficit,
            ..
        }) => assert!((deficit - 0.0075).abs() < 1e-12, "{deficit}"),
        other => panic!("{other:?}"),
    }
    // Stanford link 5: (0.003, 0.0004, 0) breaks A + B ≥ C by 0.0026.
    let stanford = ArmModel::stanford();
    let e = to_mjcf(&stanford, None).unwrap_err();
    match &e {
        MjcfError::Unrepresentable {
            joint: Some(4),
            name,
            deficit,
            ..
        } => {
            assert_eq!(name, "joint5");
            assert!((deficit - 0.0026).abs() < 1e-12, "{deficit}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(e.joint(), Some(4));
    assert!(
        e.to_string()
            .starts_with("joint 4 (joint5): link: principal moments"),
        "{e}"
    );
    let xml = to_mjcf_with(
        &stanford,
        None,
        &MjcfOptions {
            repair_inertia: true,
            ..MjcfOptions::default()
        },
    )
    .unwrap();
    assert!(
        xml.contains("link5 (joint5): principal moments") && xml.contains("repaired"),
        "{xml}"
    );
    // The prismatic boom: a link that only translates would be made isotropic, exactly.
    assert_eq!(motions(&stanford)[2], Motion::General);
}

#[test]
fn translating_and_parallel_chains_are_classified() {
    let joint = |kind, axis: Vector3<f64>, x: f64| Joint {
        name: format!("j{x}"),
        kind,
        placement: Isometry3::translation(x, 0.0, 0.0),
        axis: nalgebra::Unit::new_normalize(axis),
        link: Inertia::from_components(1.0, [0.1, 0.0, 0.0], [0.0, 0.0, 0.01, 0.0, 0.0, 0.0]),
        min_position: -1.0,
        max_position: 1.0,
        drive: Drive::ideal(),
    };
    // A slide, then two parallel hinges (a SCARA without its wrist).
    let arm = ArmModel::new(
        "scara",
        vec![
            joint(JointKind::Prismatic, Vector3::z(), 0.0),
            joint(JointKind::Revolute, Vector3::z(), 0.3),
            joint(JointKind::Revolute, Vector3::z(), 0.5),
        ],
        Isometry3::identity(),
        ArmModel::GRAVITY,
    )
    .unwrap();
    let m = motions(&arm);
    assert_eq!(m[0], Motion::Translation);
    assert!(matches!(m[1], Motion::OneDirection { on_line: false, .. }));
    assert!(matches!(m[2], Motion::OneDirection { on_line: false, .. }));
    let xml = to_mjcf(&arm, None).unwrap();
    assert!(
        xml.contains("the link only translates")
            && xml.contains("replaced by 0.01 kg·m² about every axis"),
        "{xml}"
    );
    // A second joint named as the first.
    let mut twice = arm.joints().to_vec();
    twice[2].name = "j0".into();
    let arm = ArmModel::new("twice", twice, Isometry3::identity(), ArmModel::GRAVITY).unwrap();
    assert_eq!(
        to_mjcf(&arm, None),
        Err(MjcfError::DuplicateName {
            first: 0,
            second: 2,
            name: "j0".into()
        })
    );
}

#[test]
fn refusals_name_what_is_wrong() {
    let arm = ArmModel::vicarm();
    let bad = Payload::from_components(-2.0, [0.0; 3], [0.0; 6]);
    let e = to_mjcf(&arm, Some(&bad)).unwrap_err();
    assert!(
        matches!(
            e,
            MjcfError::Model(ModelError::InvalidArmParameter {
                part: "payload",
                quantity: "mass",
                ..
            })
        ),
        "{e:?}"
    );
    let e = to_mjcf_with(
        &arm,
        None,
        &MjcfOptions {
            timestep: 0.0,
            ..MjcfOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "timestep = 0 is invalid: must be finite and positive (s)"
    );
    // Names are escaped.
    let mut j = arm.joints().to_vec();
    j[0].name = "a\"<b>&--c-".into();
    let odd = ArmModel::new("odd-", j, *arm.flange(), ArmModel::GRAVITY).unwrap();
    let xml = to_mjcf(&odd, None).unwrap();
    assert!(xml.contains("name=\"a&quot;&lt;b&gt;&amp;--c-\""), "{xml}");
    assert!(
        xml.contains("<mujoco model=\"odd-\">") && xml.contains("arm model \"odd- \""),
        "{xml}"
    );
    assert_eq!(comment("a---b-"), "a- - -b- ");
}

#[test]
fn the_drive_and_limits_are_written() {
    let arm = ArmModel::vicarm();
    let xml = to_mjcf(&arm, None).unwrap();
    let d = &arm.joints()[1].drive;
    assert!(
        xml.contains(&format!(
            "damping=\"{}\" armature=\"{}\"",
            num(d.viscous_link()),
            num(d.armature())
        )),
        "{xml}"
    );
    assert!(xml.contains("<motor name=\"joint2\" joint=\"joint2\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"-20 20\""), "{xml}");
    assert!(xml.contains("gravity=\"0 0 -9.81\""));
    assert!(
        !xml.contains("payload"),
        "no payload on the arm, none given"
    );
    // An ideal drive is unlimited; an infinite range unlimited too.
    let mut stanford = ArmModel::stanford();
    stanford
        .set_joint_range(0, f64::NEG_INFINITY, f64::INFINITY)
        .unwrap();
    let xml = to_mjcf_with(
        &stanford,
        None,
        &MjcfOptions {
            repair_inertia: true,
            ..MjcfOptions::default()
        },
    )
    .unwrap();
    assert!(
        xml.contains("<joint name=\"joint1\" type=\"hinge\" axis=\"0 0 1\" limited=\"false\""),
        "{xml}"
    );
    assert!(xml.contains("type=\"slide\""));
    assert!(xml.contains("ctrllimited=\"false\" forcelimited=\"false\""));
}
