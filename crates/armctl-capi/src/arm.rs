//! The arm: a built-in model by name, or a URDF (a file or its text) for the chain to a tip link.

use crate::{
    fail, free_handle, guard, joints, new_handle, reference, text, write_out, ArmctlStatus, Failure,
};
use armctl::arm::{flange_pose, ArmModel, ModelError};
use std::ffi::c_char;

/// An arm model (opaque). Made by `armctl_arm_builtin` or `armctl_arm_from_urdf_*`, freed by
/// `armctl_arm_free`; a controller or a plant made from it keeps its own copy.
pub struct ArmctlArm {
    pub(crate) model: ArmModel,
}

/// The built-in arms' names.
const BUILTIN: [&str; 4] = ["vicarm", "puma560", "puma560_modified", "stanford"];

fn builtin(name: &str) -> Option<ArmModel> {
    match name {
        "vicarm" => Some(ArmModel::vicarm()),
        "puma560" => Some(ArmModel::puma560()),
        "puma560_modified" => Some(ArmModel::puma560_modified()),
        "stanford" => Some(ArmModel::stanford()),
        _ => None,
    }
}

fn model_failure(e: ModelError) -> Failure {
    fail(ArmctlStatus::ModelError, e)
}

/// A built-in arm by `name`: `"vicarm"` (the paper's arm), `"puma560"`, `"puma560_modified"` or
/// `"stanford"`. Into `*out`; null there on failure.
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_builtin(
    name: *const c_char,
    out: *mut *mut ArmctlArm,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let name = text(name, "name")?;
            builtin(name)
                .map(|model| ArmctlArm { model })
                .ok_or_else(|| {
                    fail(
                        ArmctlStatus::InvalidArgument,
                        format_args!(
                            "no built-in arm '{name}'; the built-in arms: {}",
                            BUILTIN.join(", ")
                        ),
                    )
                })
        })
    })
}

/// An arm from the URDF file at `path`, for the chain from the root to `tip_link` (null: the
/// tree's single leaf). A file that cannot be read is `ARMCTL_STATUS_FILE_ERROR`, a URDF that does
/// not parse or gives no chain `ARMCTL_STATUS_MODEL_ERROR`. Into `*out`; null there on failure.
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_from_urdf_file(
    path: *const c_char,
    tip_link: *const c_char,
    out: *mut *mut ArmctlArm,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let path = text(path, "path")?;
            let tip = if tip_link.is_null() {
                None
            } else {
                Some(text(tip_link, "tip_link")?)
            };
            let xml = std::fs::read_to_string(path).map_err(|e| {
                fail(
                    ArmctlStatus::FileError,
                    format_args!("{path}: cannot read: {e}"),
                )
            })?;
            ArmModel::from_urdf_str_with_tip(&xml, tip)
                .map(|model| ArmctlArm { model })
                .map_err(model_failure)
        })
    })
}

/// An arm from URDF text `xml`, for the chain from the root to `tip_link` (null: the tree's
/// single leaf). Into `*out`; null there on failure.
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_from_urdf_string(
    xml: *const c_char,
    tip_link: *const c_char,
    out: *mut *mut ArmctlArm,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let xml = text(xml, "xml")?;
            let tip = if tip_link.is_null() {
                None
            } else {
                Some(text(tip_link, "tip_link")?)
            };
            ArmModel::from_urdf_str_with_tip(xml, tip)
                .map(|model| ArmctlArm { model })
                .map_err(model_failure)
        })
    })
}

/// Free an arm; null is ignored. Controllers and plants made from it are unaffected.
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_free(arm: *mut ArmctlArm) {
    unsafe { free_handle(arm) }
}

/// The arm's joint count into `*dof`.
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_dof(arm: *const ArmctlArm, dof: *mut usize) -> ArmctlStatus {
    guard(|| unsafe {
        let arm = reference(arm, "arm")?;
        write_out(dof, "dof", arm.model.dof())
    })
}

/// Each joint's position range into `min` and `max` (rad, m for a prismatic joint), `len` entries
/// each, the joint count.
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_joint_range(
    arm: *const ArmctlArm,
    min: *mut f64,
    max: *mut f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let arm = reference(arm, "arm")?;
        let n = arm.model.dof();
        let min = crate::joints_mut(min, len, n, "min")?;
        let max = crate::joints_mut(max, len, n, "max")?;
        for (j, joint) in arm.model.joints().iter().enumerate() {
            min[j] = joint.min_position;
            max[j] = joint.max_position;
        }
        Ok(())
    })
}

/// The flange's pose at joint positions `position` (`len` entries, rad or m) in the base frame:
/// a homogeneous 4×4 matrix into `pose`, row-major (rotation, and translation in m in the last
/// column).
#[no_mangle]
pub unsafe extern "C" fn armctl_arm_flange_pose(
    arm: *const ArmctlArm,
    position: *const f64,
    len: usize,
    pose: *mut f64,
) -> ArmctlStatus {
    guard(|| unsafe {
        let arm = reference(arm, "arm")?;
        let q = joints(position, len, arm.model.dof(), "position")?;
        if pose.is_null() {
            return Err(fail(ArmctlStatus::NullArgument, "pose is null"));
        }
        let m = flange_pose(&arm.model, q)
            .map_err(|e| fail(ArmctlStatus::InvalidArgument, e))?
            .to_homogeneous();
        let pose = std::slice::from_raw_parts_mut(pose, 16);
        for r in 0..4 {
            for c in 0..4 {
                pose[4 * r + c] = m[(r, c)];
            }
        }
        Ok(())
    })
}
