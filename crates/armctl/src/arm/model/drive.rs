//! The drive train of one joint.

/// The drive train of one joint: motor, gearbox, friction, current limit and brake.
///
/// Motor-side quantities are as a motor catalogue or Corke's toolbox gives them; use the
/// `*_link` methods for their effect at the joint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Drive {
    /// Gear ratio, motor turns per joint turn (magnitude; ≥ 1 for a reduction, 1 for direct drive).
    pub gear_ratio: f64,
    /// Rotor inertia on the motor shaft, kg·m² (m² kg for a prismatic drive's reflected mass).
    pub rotor_inertia: f64,
    /// Viscous friction on the motor shaft, N·m·s/rad.
    pub viscous: f64,
    /// Coulomb friction on the motor shaft while the joint moves in its positive direction,
    /// N·m (≥ 0). (Corke's toolbox convention: `Tc[0]` applies for positive joint velocity.)
    pub coulomb_positive: f64,
    /// Coulomb friction on the motor shaft while the joint moves in its negative direction,
    /// N·m (≥ 0, a magnitude).
    pub coulomb_negative: f64,
    /// Breakaway (static) friction on the motor shaft for a push in the joint's positive
    /// direction, N·m (≥ Coulomb).
    pub stiction_positive: f64,
    /// Breakaway (static) friction on the motor shaft for a push in the joint's negative
    /// direction, N·m (≥ Coulomb, a magnitude).
    pub stiction_negative: f64,
    /// Motor torque constant, N·m/A.
    pub torque_constant: f64,
    /// Largest motor current the amplifier delivers, A.
    pub current_limit: f64,
    /// No-load joint speed at full amplifier voltage, rad/s (m/s): the available torque falls
    /// linearly from its stall value to zero at this speed (back-EMF). Infinite for no limit.
    pub no_load_speed: f64,
    /// The joint's rated top speed, rad/s (m/s), where the description gives one apart from
    /// the motor's no-load speed (a URDF's `<limit velocity>`); infinite for none. The
    /// controller's default velocity limit is the lower of this and half the no-load speed.
    #[serde(default = "infinite", skip_serializing_if = "is_infinite")]
    pub max_speed: f64,
    /// Brake holding torque at the joint, N·m (N); zero for no brake.
    pub brake_torque: f64,
    /// Gear backlash: total free play at the joint, rad (m); zero for none.
    pub backlash: f64,
}

pub(super) fn infinite() -> f64 {
    f64::INFINITY
}

// JSON has no infinity (serde_json writes it as null): an unlimited speed is left out instead
pub(super) fn is_infinite(v: &f64) -> bool {
    *v == f64::INFINITY
}

impl Drive {
    /// The speed limit a controller takes by default, rad/s (m/s): the rated top speed
    /// ([`Drive::max_speed`]) or half the no-load speed (where the back-EMF leaves half the
    /// stall torque), whichever is lower.
    pub fn default_speed_limit(&self) -> f64 {
        self.max_speed.min(0.5 * self.no_load_speed)
    }

    /// A drive with no gearbox, no friction, no rotor, no brake and no torque limit.
    pub fn ideal() -> Self {
        Self {
            gear_ratio: 1.0,
            rotor_inertia: 0.0,
            viscous: 0.0,
            coulomb_positive: 0.0,
            coulomb_negative: 0.0,
            stiction_positive: 0.0,
            stiction_negative: 0.0,
            torque_constant: 1.0,
            current_limit: f64::INFINITY,
            no_load_speed: f64::INFINITY,
            max_speed: f64::INFINITY,
            brake_torque: 0.0,
            backlash: 0.0,
        }
    }

    /// Rotor inertia seen at the joint (`Jm·G²`), kg·m².
    pub fn armature(&self) -> f64 {
        self.rotor_inertia * self.gear_ratio * self.gear_ratio
    }

    /// Viscous friction seen at the joint (`B·G²`), N·m·s/rad.
    pub fn viscous_link(&self) -> f64 {
        self.viscous * self.gear_ratio * self.gear_ratio
    }

    /// Coulomb friction magnitude at the joint for motion in the direction `sign(velocity)`, N·m.
    pub fn coulomb_link(&self, positive: bool) -> f64 {
        self.gear_ratio
            * if positive {
                self.coulomb_positive
            } else {
                self.coulomb_negative
            }
    }

    /// Breakaway friction magnitude at the joint for a push in the direction given, N·m.
    pub fn stiction_link(&self, positive: bool) -> f64 {
        self.gear_ratio
            * if positive {
                self.stiction_positive
            } else {
                self.stiction_negative
            }
    }

    /// Stall torque at the joint (`Kt·Imax·G`), N·m: the most the drive can deliver at rest.
    pub fn max_torque(&self) -> f64 {
        self.torque_constant * self.current_limit * self.gear_ratio
    }
}
