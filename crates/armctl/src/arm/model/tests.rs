use super::*;

fn joint(i: usize) -> Joint {
    Joint {
        name: format!("j{i}"),
        kind: JointKind::Revolute,
        placement: Isometry3::translation(0.0, 0.0, 0.1),
        axis: Vector3::y_axis(),
        link: Inertia::from_components(1.0, [0.05, 0.0, 0.0], [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0]),
        min_position: -3.0,
        max_position: 3.0,
        // Finite limits: JSON, used below, has no infinity.
        drive: Drive {
            current_limit: 10.0,
            no_load_speed: 5.0,
            ..Drive::ideal()
        },
    }
}

#[test]
fn more_joints_than_max_dof_never_make_a_model() {
    // The boundary: MAX_DOF joints are a model, and its dynamics run.
    let most = ArmModel::new(
        "most",
        (0..MAX_DOF).map(joint).collect(),
        Isometry3::identity(),
        ArmModel::GRAVITY,
    )
    .unwrap();
    let mut m = vec![0.0; MAX_DOF * MAX_DOF];
    most.mass_matrix(&[0.1; MAX_DOF], &mut m).unwrap();
    // One more is refused by the constructor (before, pushing it onto the public `joints`
    // made the dynamics index past their fixed arrays and panic) ...
    let too_many: Vec<Joint> = (0..=MAX_DOF).map(joint).collect();
    assert_eq!(
        ArmModel::new(
            "too many",
            too_many.clone(),
            Isometry3::identity(),
            ArmModel::GRAVITY
        ),
        Err(ModelError::JointCount {
            got: MAX_DOF + 1,
            max: MAX_DOF
        })
    );
    assert_eq!(
        ArmModel::new("none", vec![], Isometry3::identity(), ArmModel::GRAVITY),
        Err(ModelError::JointCount {
            got: 0,
            max: MAX_DOF
        })
    );
    // ... and by deserialisation, the other way in.
    let mut json = serde_json::to_value(&most).unwrap();
    json["joints"] = serde_json::to_value(&too_many).unwrap();
    let e = serde_json::from_value::<ArmModel>(json)
        .unwrap_err()
        .to_string();
    assert!(e.contains("between 1 and 12 joints, got 13"), "{e}");
    // A valid model survives the round trip unchanged.
    let back: ArmModel = serde_json::from_str(&serde_json::to_string(&most).unwrap()).unwrap();
    assert_eq!(back, most);
}

#[test]
fn an_invalid_joint_never_makes_a_model() {
    let mut bad = joint(2);
    bad.drive.no_load_speed = 0.0;
    let joints = vec![joint(0), joint(1), bad];
    assert_eq!(
        ArmModel::new(
            "bad",
            joints.clone(),
            Isometry3::identity(),
            ArmModel::GRAVITY
        ),
        Err(ModelError::InvalidParameter {
            joint: 2,
            name: "j2".into(),
            quantity: "no_load_speed",
            value: 0.0,
            reason: "must be positive (infinite for none)"
        })
    );
    let nan_flange = Isometry3::translation(0.0, f64::NAN, 0.0);
    assert!(matches!(
        ArmModel::new("flange", vec![joint(0)], nan_flange, ArmModel::GRAVITY),
        Err(ModelError::InvalidArmParameter { part: "flange", .. })
    ));
    assert!(matches!(
        ArmModel::new(
            "gravity",
            vec![joint(0)],
            Isometry3::identity(),
            Vector3::new(0.0, 0.0, f64::INFINITY)
        ),
        Err(ModelError::InvalidArmParameter {
            part: "gravity",
            ..
        })
    ));
    let mut json = serde_json::to_value(
        ArmModel::new(
            "ok",
            vec![joint(0), joint(1)],
            Isometry3::identity(),
            ArmModel::GRAVITY,
        )
        .unwrap(),
    )
    .unwrap();
    json["joints"] = serde_json::to_value(&joints).unwrap();
    assert!(serde_json::from_value::<ArmModel>(json)
        .unwrap_err()
        .to_string()
        .contains("no_load_speed"));
}

#[test]
fn setters_check_name_the_joint_and_keep_the_model_on_refusal() {
    let mut m = ArmModel::puma560();
    let before = m.clone();
    let mut d = m.joints()[3].drive;
    d.stiction_positive = 0.5 * d.coulomb_positive;
    assert!(matches!(
        m.set_drive(3, d),
        Err(ModelError::InvalidParameter {
            joint: 3,
            quantity: "stiction_positive",
            ..
        })
    ));
    assert!(matches!(
        m.set_joint_range(1, 1.0, -1.0),
        Err(ModelError::InvalidParameter {
            joint: 1,
            quantity: "min_position",
            ..
        })
    ));
    assert!(matches!(
        m.set_joint_range(1, f64::NAN, 1.0),
        Err(ModelError::InvalidParameter { joint: 1, .. })
    ));
    let mut link = m.joints()[4].link;
    link.inertia[(0, 1)] = 1.0; // no longer symmetric
    assert!(matches!(
        m.set_link(4, link),
        Err(ModelError::InvalidParameter {
            joint: 4,
            quantity: "inertia",
            ..
        })
    ));
    assert_eq!(
        m.set_drive(6, Drive::ideal()),
        Err(ModelError::NoSuchJoint { joint: 6, dof: 6 })
    );
    assert!(m.set_gravity(Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    assert_eq!(m, before, "every refused change left the model as it was");
    assert!(matches!(
        m.set_backlash(-1e-3),
        Err(ModelError::InvalidParameter {
            joint: 0,
            quantity: "backlash",
            ..
        })
    ));
    assert!(m.set_backlash(f64::NAN).is_err());
    assert_eq!(m, before, "every refused change left the model as it was");
    // Accepted changes take effect.
    m.set_backlash(2e-3).unwrap();
    assert!(m.joints().iter().all(|j| j.drive.backlash == 2e-3));
    m.set_joint_range(1, -1.0, 1.0).unwrap();
    assert_eq!(
        (m.joints()[1].min_position, m.joints()[1].max_position),
        (-1.0, 1.0)
    );
    m.set_drive(0, Drive::ideal()).unwrap();
    assert_eq!(m.joints()[0].drive, Drive::ideal());
}

#[test]
fn arm_wide_and_table_errors_name_what_is_wrong() {
    let mut m = ArmModel::vicarm();
    let e = m
        .set_payload(Payload::from_components(-1.0, [0.0; 3], [0.0; 6]))
        .unwrap_err();
    assert_eq!(
        e,
        ModelError::InvalidArmParameter {
            part: "payload",
            quantity: "mass",
            value: -1.0,
            reason: "must be finite and non-negative"
        }
    );
    let text = e.to_string();
    assert_eq!(
        text,
        "payload: mass = -1 is invalid: must be finite and non-negative"
    );
    let row = DhLink {
        a: 0.1,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
    };
    let e = ArmModel::from_dh(
        "short",
        DhConvention::Standard,
        &[row; 3],
        &[Inertia::zero(); 2],
        &[(-1.0, 1.0); 3],
        &[Drive::ideal(); 3],
        Isometry3::identity(),
    )
    .unwrap_err();
    assert_eq!(
        e,
        ModelError::TableLength {
            table: "links",
            expected: 3,
            got: 2
        }
    );
    assert_eq!(
        e.to_string(),
        "links: 2 entries for 3 DH rows (one per row is needed)"
    );
}
