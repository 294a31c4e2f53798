//! The simulated arm: what a program drives before it drives a robot.

use crate::arm::ArmctlArm;
use crate::{
    fail, free_handle, guard, joints, joints_mut, new_handle, reference, reference_mut,
    ArmctlStatus, Failure,
};
use armctl::arm::Payload;
use armctl::sim::{Plant, PlantConfig, SimError};

/// A simulated arm (opaque): rigid-body dynamics with the drives' friction, stiction, backlash,
/// saturation and brakes and noisy sensors; made by `armctl_plant_new`, freed by
/// `armctl_plant_free`.
pub struct ArmctlPlant {
    plant: Plant,
}

fn sim_failure(e: SimError) -> Failure {
    fail(ArmctlStatus::SimError, e)
}

/// A plant of `arm` at rest at its zero position, its noise drawn from `seed` (the same seed, the
/// same run, bit for bit), into `*out`. `rigid_body`: the rigid-body dynamics alone (no friction,
/// backlash, drive limits or brakes; ideal sensors); otherwise every effect on, the paper's
/// sensors (a 4000-count encoder, 20 % tachometer noise) and brakes engaged until a command
/// releases them.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_new(
    arm: *const ArmctlArm,
    seed: u64,
    rigid_body: bool,
    out: *mut *mut ArmctlPlant,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let arm = reference(arm, "arm")?;
            let config = if rigid_body {
                PlantConfig::rigid_body()
            } else {
                PlantConfig::default()
            };
            Plant::new(arm.model.clone(), config, seed)
                .map(|plant| ArmctlPlant { plant })
                .map_err(sim_failure)
        })
    })
}

/// Free a plant; null is ignored.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_free(plant: *mut ArmctlPlant) {
    unsafe { free_handle(plant) }
}

/// Put the arm at `position` (rad) moving at `velocity` (rad/s), `len` entries each; a position
/// outside a joint's range is refused, naming it.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_reset(
    plant: *mut ArmctlPlant,
    position: *const f64,
    velocity: *const f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let p = reference_mut(plant, "plant")?;
        let n = p.plant.dof();
        let q = joints(position, len, n, "position")?;
        let qd = joints(velocity, len, n, "velocity")?;
        for (j, joint) in p.plant.model().joints().iter().enumerate() {
            if !(joint.min_position..=joint.max_position).contains(&q[j]) {
                return Err(fail(
                    ArmctlStatus::SimError,
                    format_args!(
                        "joint {j}: position {:?} lies outside the joint's range [{:?}, {:?}]",
                        q[j], joint.min_position, joint.max_position
                    ),
                ));
            }
        }
        p.plant.reset(q, qd).map_err(sim_failure)
    })
}

/// What the sensors read now: the time (s) into `*time`, positions (rad) and velocities (rad/s)
/// into `position` and `velocity`, `len` entries each.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_measure(
    plant: *const ArmctlPlant,
    time: *mut f64,
    position: *mut f64,
    velocity: *mut f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let p = reference(plant, "plant")?;
        let n = p.plant.dof();
        let time = reference_mut(time, "time")?;
        let position = joints_mut(position, len, n, "position")?;
        let velocity = joints_mut(velocity, len, n, "velocity")?;
        let m = p.plant.measure();
        *time = m.time;
        position.copy_from_slice(m.position.as_slice());
        velocity.copy_from_slice(m.velocity.as_slice());
        Ok(())
    })
}

/// The true state, which no sensor reads: the links' positions (rad) and velocities (rad/s), and
/// the drive shafts' positions in joint units (rad; they differ from the links' by the gears'
/// backlash), `len` entries each.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_true_state(
    plant: *const ArmctlPlant,
    position: *mut f64,
    velocity: *mut f64,
    drive_position: *mut f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let p = reference(plant, "plant")?;
        let n = p.plant.dof();
        let position = joints_mut(position, len, n, "position")?;
        let velocity = joints_mut(velocity, len, n, "velocity")?;
        let drive_position = joints_mut(drive_position, len, n, "drive_position")?;
        let s = p.plant.state();
        position.copy_from_slice(&s.position[..n]);
        velocity.copy_from_slice(&s.velocity[..n]);
        drive_position.copy_from_slice(&s.motor_position[..n]);
        Ok(())
    })
}

/// Advance one period with the drives commanded `torque` (N·m, `len` entries). Allocation-free;
/// a NaN torque or one the step cannot take is refused, naming the joint, the state unchanged.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_step(
    plant: *mut ArmctlPlant,
    torque: *const f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let p = reference_mut(plant, "plant")?;
        let n = p.plant.dof();
        let torque = joints(torque, len, n, "torque")?;
        p.plant.step(torque).map_err(sim_failure)
    })
}

/// Put a payload at the flange the controller is not told of: `mass` kg with its centre of mass at
/// `com` (3 entries, m, in the flange frame), a point mass. A mass of 0 takes it off.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_set_payload(
    plant: *mut ArmctlPlant,
    mass: f64,
    com: *const f64,
) -> ArmctlStatus {
    guard(|| unsafe {
        let p = reference_mut(plant, "plant")?;
        let com = joints(com, 3, 3, "com")?;
        p.plant
            .set_payload(Payload::from_components(
                mass,
                [com[0], com[1], com[2]],
                [0.0; 6],
            ))
            .map_err(sim_failure)
    })
}

/// Engage (`true`) or release (`false`) every joint's brake.
#[no_mangle]
pub unsafe extern "C" fn armctl_plant_set_brakes(
    plant: *mut ArmctlPlant,
    engaged: bool,
) -> ArmctlStatus {
    guard(|| unsafe {
        reference_mut(plant, "plant")?.plant.set_brakes(engaged);
        Ok(())
    })
}
