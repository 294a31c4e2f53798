//! The scenario key and reason behind a refusal of the core (controller, plant, payload,
//! planner): a core error names its quantity, a scenario error names the file's key.

use super::*;

/// The scenario key of a quantity the controller names in its refusal.
pub(super) fn controller_key(quantity: &str, joint: Option<usize>) -> String {
    let base = match quantity {
        "dt" => "plant.dt".to_string(),
        "servo.integral.horizon" => "controller.servo.integral_horizon".to_string(),
        "servo.smoothing" => "controller.servo.smoothing_memory".to_string(),
        "servo.feedforward.payload" => "controller.servo.payload_feedforward".to_string(),
        q if q.starts_with("gains.") => {
            return format!(
                "controller.custom_gains[{}].{}",
                joint.unwrap_or(0),
                &q["gains.".len()..]
            );
        }
        q => format!("controller.{q}"),
    };
    match joint {
        Some(j)
            if [
                "controller.max_velocity",
                "controller.max_acceleration",
                "controller.max_torque",
                "controller.alarm_error",
                "controller.max_torque_rate",
                "controller.max_jerk",
            ]
            .contains(&base.as_str()) =>
        {
            format!("{base}[{j}]")
        }
        _ => base,
    }
}

pub(super) fn controller_error(cx: &Ctx, e: &ControlError) -> ScenarioError {
    match e {
        ControlError::InvalidConfig(armctl::InvalidSetting {
            joint,
            quantity,
            value,
            reason,
        }) => {
            let j = joint.map(|j| format!("joint {j}: ")).unwrap_or_default();
            cx.invalid(
                &controller_key(quantity, *joint),
                format!("{j}{value} {reason}"),
            )
        }
        ControlError::Length {
            what,
            expected,
            got,
        } => cx.at(
            ErrorKind::WrongType,
            &controller_key(what, None),
            format!("{got} entries; the arm has {expected} joints"),
        ),
        ControlError::NotFinite {
            joint,
            quantity,
            value,
        } => cx.invalid(
            &controller_key(quantity, Some(*joint)),
            format!("{value} is not a finite number"),
        ),
        other => cx.invalid("controller", other.to_string()),
    }
}

pub(super) fn plant_key(quantity: &str) -> &'static str {
    match quantity {
        "dt" => "plant.dt",
        "substeps" => "plant.substeps",
        "backlash_substeps" => "plant.backlash_substeps",
        "backlash_frequency" => "plant.backlash_frequency",
        "backlash_damping_ratio" => "plant.backlash_damping_ratio",
        "end_stop_frequency" => "plant.end_stop_frequency",
        "end_stop_damping_ratio" => "plant.end_stop_damping_ratio",
        "brake_release_threshold" => "plant.brakes.release_threshold",
        "velocity_noise" => "plant.sensors.velocity_noise",
        "velocity_noise_floor" => "plant.sensors.velocity_noise_floor",
        "encoder_counts" => "plant.sensors.encoder_counts",
        "delay_ticks" => "plant.sensors.delay_ticks",
        "back_emf" => "plant.back_emf",
        "rotor_inertia" => "plant.armature",
        "tank corner" => "medium",
        "linear_drag" => "medium.linear_drag",
        "quadratic_drag" => "medium.quadratic_drag",
        _ => "plant",
    }
}

pub(super) fn plant_error(cx: &Ctx, e: &SimError, medium_key: &str) -> ScenarioError {
    match e {
        SimError::InvalidConfig(armctl::InvalidSetting {
            joint,
            quantity,
            value,
            reason,
        }) => {
            let mut key = plant_key(quantity).to_string();
            if key.starts_with("medium") {
                key = key.replacen("medium", medium_key, 1);
            }
            let j = joint.map(|j| format!("joint {j}: ")).unwrap_or_default();
            cx.invalid(&key, format!("{j}{quantity} = {value}: {reason}"))
        }
        SimError::DragTooStiff { .. } => cx.invalid(medium_key, e.to_string()),
        other => cx.invalid("plant", other.to_string()),
    }
}

pub(super) fn payload_error(cx: &Ctx, key: &str, e: &SimError) -> ScenarioError {
    match e {
        SimError::Model(ModelError::InvalidArmParameter {
            quantity,
            value,
            reason,
            ..
        }) => {
            let field = match *quantity {
                "mass" => "mass",
                "centre of mass" => "com",
                _ => "inertia",
            };
            cx.invalid(
                &format!("{key}.{field}"),
                format!("{quantity} = {value}: {reason}"),
            )
        }
        other => cx.invalid(key, other.to_string()),
    }
}

pub(super) fn plan_reason(e: &PlanError) -> String {
    format!("the planner refuses it ({}): {e}", e.kind())
}

pub(super) fn move_error(cx: &Ctx, key: &str, field: &str, e: &ControlError) -> ScenarioError {
    match e {
        ControlError::Plan(p) => {
            let k = match (p, p.joint()) {
                (PlanError::TargetVelocityOutOfReach { joint, .. }, _) => {
                    format!("{key}.velocity[{joint}]")
                }
                (PlanError::Illogical { joint, .. }, _) if field == "target" => {
                    format!("{key}.velocity[{joint}]")
                }
                (_, Some(j)) if field == "target" => format!("{key}.target[{j}]"),
                _ => format!("{key}.{field}"),
            };
            cx.at(ErrorKind::IllegalMove, &k, plan_reason(p))
        }
        ControlError::Ik(ik) => cx.at(
            ErrorKind::IllegalMove,
            &format!("{key}.pose"),
            format!("no joint solution reaches the pose: {ik}"),
        ),
        ControlError::Length {
            what,
            expected,
            got,
        } => cx.at(
            ErrorKind::WrongType,
            &format!("{key}.{what}"),
            format!("{got} entries; the arm has {expected} joints"),
        ),
        ControlError::NotFinite {
            joint,
            quantity,
            value,
        } => cx.invalid(
            &format!("{key}.{quantity}[{joint}]"),
            format!("{value} is not a finite number"),
        ),
        ControlError::QueueFull { capacity } => cx.at(
            ErrorKind::IllegalMove,
            key,
            format!("more than {capacity} moves queued at once"),
        ),
        other => cx.at(ErrorKind::IllegalMove, key, other.to_string()),
    }
}
