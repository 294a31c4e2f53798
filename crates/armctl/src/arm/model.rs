//! The immutable description of an arm: its joints, links, drives and limits.
//!
//! Every joint is stored in one general form, whichever way the arm was described (standard DH,
//! modified DH or URDF):
//!
//! * `placement` — the fixed transform from the previous joint's moving frame (or the base, for
//!   the first joint) to this joint's frame, taken at zero joint position;
//! * `axis` — a unit vector in this joint's frame along which the joint turns (revolute, by the
//!   right-hand rule) or slides (prismatic);
//! * `link` — the mass properties of the body that moves with the joint, expressed in the joint's
//!   moving frame (the frame `placement` leads to, after the joint's own motion);
//! * `flange` — after the last joint, the fixed transform from its moving frame to the tool
//!   flange, where a payload is attached.
//!
//! A joint's motion is applied after its placement: the pose of joint `i`'s moving frame is
//! `pose(i-1) · placement(i) · motion(axis(i), q(i))`.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, UnitVector3, Vector3};

/// Errors in building or changing a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A number in the description is NaN, infinite, or outside the range it must lie in.
    #[error("joint {joint} ({name}): {quantity} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Index of the joint (0-based) the value belongs to; `usize::MAX` for arm-wide values.
        joint: usize,
        /// The joint's name.
        name: String,
        /// Which quantity is wrong.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The model has no joints, or more than [`ArmModel::MAX_DOF`].
    #[error("an arm needs between 1 and {max} joints, got {got}")]
    JointCount {
        /// Number of joints given.
        got: usize,
        /// The largest number supported.
        max: usize,
    },
    /// A URDF file could not be read, or lacks what the model needs.
    #[error("URDF: {element}: {reason}")]
    Urdf {
        /// The element (link or joint name, or tag) at fault.
        element: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum JointKind {
    /// Turns about its axis; position in rad, velocity in rad/s, effort in N·m.
    Revolute,
    /// Slides along its axis; position in m, velocity in m/s, effort in N.
    Prismatic,
}

/// Which Denavit–Hartenberg convention a table of [`DhLink`]s uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum DhConvention {
    /// Standard (distal) DH: link transform `Rz(θ) · Tz(d) · Tx(a) · Rx(α)`; link `i`'s mass
    /// properties are given in frame `i`, at the far end of the link.
    Standard,
    /// Modified (proximal, Craig) DH: link transform `Rx(α) · Tx(a) · Rz(θ) · Tz(d)`; link `i`'s
    /// mass properties are given in frame `i`, at the joint.
    Modified,
}

/// One row of a DH table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DhLink {
    /// Link length `a`, m.
    pub a: f64,
    /// Link twist `α`, rad.
    pub alpha: f64,
    /// Link offset `d`, m (for a prismatic joint: the offset added to the joint position).
    pub d: f64,
    /// Joint angle offset `θ`, rad (for a revolute joint: added to the joint position).
    pub theta: f64,
    /// Revolute or prismatic.
    pub kind: JointKind,
}

/// Mass properties of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body's frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in the body's frame's axes, kg·m².
    pub inertia: Matrix3<f64>,
}

impl Inertia {
    /// A body with no mass.
    pub fn zero() -> Self {
        Self { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
    }

    /// From mass (kg), centre of mass (m) and the six inertia components about the centre of
    /// mass (kg·m²) in the order `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`.
    pub fn from_components(mass: f64, com: [f64; 3], i: [f64; 6]) -> Self {
        let [ixx, iyy, izz, ixy, iyz, ixz] = i;
        Self {
            mass,
            com: Vector3::from(com),
            inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        }
    }

    /// The same body described in another frame: `to_new` maps this body's frame into the new one.
    pub fn transformed(&self, to_new: &Isometry3<f64>) -> Self {
        let r = to_new.rotation.to_rotation_matrix();
        Self {
            mass: self.mass,
            com: to_new.transform_point(&self.com.into()).coords,
            inertia: r.matrix() * self.inertia * r.matrix().transpose(),
        }
    }

    /// Two bodies rigidly joined, both described in the same frame.
    pub fn combined(&self, other: &Inertia) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            // Massless: rotational inertias still add (a massless body may carry pure inertia).
            return Self { mass: 0.0, com: Vector3::zeros(), inertia: self.inertia + other.inertia };
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |body: &Inertia| {
            let d = body.com - c;
            body.inertia + body.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Self { mass: m, com: c, inertia: shift(self) + shift(other) }
    }
}

/// A load held at the flange. The model's controller may or may not be told of it; the plant
/// always feels it.
pub type Payload = Inertia;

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
    /// Brake holding torque at the joint, N·m (N); zero for no brake.
    pub brake_torque: f64,
    /// Gear backlash: total free play at the joint, rad (m); zero for none.
    pub backlash: f64,
}

impl Drive {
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
        self.gear_ratio * if positive { self.coulomb_positive } else { self.coulomb_negative }
    }

    /// Breakaway friction magnitude at the joint for a push in the direction given, N·m.
    pub fn stiction_link(&self, positive: bool) -> f64 {
        self.gear_ratio * if positive { self.stiction_positive } else { self.stiction_negative }
    }

    /// Stall torque at the joint (`Kt·Imax·G`), N·m: the most the drive can deliver at rest.
    pub fn max_torque(&self) -> f64 {
        self.torque_constant * self.current_limit * self.gear_ratio
    }
}

/// One joint and the link it moves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Joint {
    /// Name, for messages and logs.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the previous joint's moving frame (the base for joint 0) to this
    /// joint's frame at zero position (m, rad).
    pub placement: Isometry3<f64>,
    /// Unit axis of motion in this joint's frame.
    pub axis: UnitVector3<f64>,
    /// Mass properties of the link this joint moves, in the joint's moving frame.
    pub link: Inertia,
    /// Lowest allowed position, rad (m).
    pub min_position: f64,
    /// Highest allowed position, rad (m).
    pub max_position: f64,
    /// The drive train.
    pub drive: Drive,
}

/// An arm: a serial chain of joints from a fixed base to a flange.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArmModel {
    /// Name of the model.
    pub name: String,
    /// The joints from base to flange.
    pub joints: Vec<Joint>,
    /// Fixed transform from the last joint's moving frame to the flange (m, rad).
    pub flange: Isometry3<f64>,
    /// Gravity acceleration in the base frame, m/s².
    pub gravity: Vector3<f64>,
    /// The load held at the flange, in the flange frame.
    pub payload: Payload,
    /// The DH table the model was built from, when it was built from one.
    pub dh: Option<(DhConvention, Vec<DhLink>)>,
}

/// Rotation by `angle` (rad) about x.
fn rot_x(angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle))
}

/// Rotation by `angle` (rad) about z.
fn rot_z(angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle))
}

fn trans(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

impl ArmModel {
    /// Most joints a model may have (the dynamics work in fixed-size scratch space of this size).
    pub const MAX_DOF: usize = crate::MAX_DOF;

    /// Standard gravity, pointing down the base frame's z axis, m/s².
    pub const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints from base to flange.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Build a model from a DH table.
    ///
    /// `links[i]` are link `i`'s mass properties in DH frame `i` (the convention says where that
    /// frame is); `base` places DH frame 0 in the world. Ranges and drives are per joint.
    pub fn from_dh(
        name: &str,
        convention: DhConvention,
        table: &[DhLink],
        links: &[Inertia],
        ranges: &[(f64, f64)],
        drives: &[Drive],
        base: Isometry3<f64>,
    ) -> Result<Self, ModelError> {
        let n = table.len();
        if n == 0 || n > Self::MAX_DOF {
            return Err(ModelError::JointCount { got: n, max: Self::MAX_DOF });
        }
        for (what, len) in [("links", links.len()), ("ranges", ranges.len()), ("drives", drives.len())] {
            if len != n {
                return Err(ModelError::InvalidParameter {
                    joint: len.min(n),
                    name: what.into(),
                    quantity: "table length",
                    value: len as f64,
                    reason: "must have one entry per DH row",
                });
            }
        }
        // The fixed part of a DH row that is not the joint's own motion.
        let fixed_after_motion = |r: &DhLink| -> Isometry3<f64> {
            // Standard: Rz(q+θ)Tz(d)Tx(a)Rx(α) for revolute; Rz(θ)Tz(q+d)Tx(a)Rx(α) for prismatic.
            // Rz and Tz commute, so both are motion(q) · Rz(θ)Tz(d)Tx(a)Rx(α).
            rot_z(r.theta) * trans(0.0, 0.0, r.d) * trans(r.a, 0.0, 0.0) * rot_x(r.alpha)
        };
        let mut joints = Vec::with_capacity(n);
        let flange;
        match convention {
            DhConvention::Standard => {
                // Joint i moves about z of DH frame i-1; then the fixed part of row i leads to
                // DH frame i, in which link i's mass properties are given.
                let mut placement = base;
                for i in 0..n {
                    let fixed = fixed_after_motion(&table[i]);
                    joints.push(Joint {
                        name: format!("joint{}", i + 1),
                        kind: table[i].kind,
                        placement,
                        axis: Vector3::z_axis(),
                        link: links[i].transformed(&fixed),
                        min_position: ranges[i].0,
                        max_position: ranges[i].1,
                        drive: drives[i],
                    });
                    placement = fixed;
                }
                flange = placement;
            }
            DhConvention::Modified => {
                // Row i: Rx(α)Tx(a) then Rz(θ)Tz(d) then motion; DH frame i is the moving frame.
                for i in 0..n {
                    let r = &table[i];
                    let mut placement = rot_x(r.alpha) * trans(r.a, 0.0, 0.0) * rot_z(r.theta) * trans(0.0, 0.0, r.d);
                    if i == 0 {
                        placement = base * placement;
                    }
                    joints.push(Joint {
                        name: format!("joint{}", i + 1),
                        kind: r.kind,
                        placement,
                        axis: Vector3::z_axis(),
                        link: links[i],
                        min_position: ranges[i].0,
                        max_position: ranges[i].1,
                        drive: drives[i],
                    });
                }
                flange = Isometry3::identity();
            }
        }
        let model = Self {
            name: name.into(),
            joints,
            flange,
            gravity: Self::GRAVITY,
            payload: Inertia::zero(),
            dh: Some((convention, table.to_vec())),
        };
        model.validate()?;
        Ok(model)
    }

    /// Check every number of the model: finite, masses and inertias physical, ranges ordered,
    /// drive parameters non-negative.
    pub fn validate(&self) -> Result<(), ModelError> {
        let n = self.joints.len();
        if n == 0 || n > Self::MAX_DOF {
            return Err(ModelError::JointCount { got: n, max: Self::MAX_DOF });
        }
        for (i, j) in self.joints.iter().enumerate() {
            let bad = |quantity: &'static str, value: f64, reason: &'static str| ModelError::InvalidParameter {
                joint: i,
                name: j.name.clone(),
                quantity,
                value,
                reason,
            };
            check_inertia(&j.link).map_err(|(q, v, r)| bad(q, v, r))?;
            let p = &j.placement;
            for v in p.translation.vector.iter().chain(p.rotation.coords.iter()) {
                if !v.is_finite() {
                    return Err(bad("placement", *v, "must be finite"));
                }
            }
            if j.min_position.is_nan() || j.max_position.is_nan() {
                return Err(bad("position range", f64::NAN, "must not be NaN"));
            }
            if j.min_position > j.max_position {
                return Err(bad("min_position", j.min_position, "must not exceed max_position"));
            }
            let d = &j.drive;
            let nonneg: [(&'static str, f64); 10] = [
                ("gear_ratio", d.gear_ratio),
                ("rotor_inertia", d.rotor_inertia),
                ("viscous", d.viscous),
                ("coulomb_positive", d.coulomb_positive),
                ("coulomb_negative", d.coulomb_negative),
                ("stiction_positive", d.stiction_positive),
                ("stiction_negative", d.stiction_negative),
                ("torque_constant", d.torque_constant),
                ("brake_torque", d.brake_torque),
                ("backlash", d.backlash),
            ];
            for (q, v) in nonneg {
                if !v.is_finite() || v < 0.0 {
                    return Err(bad(q, v, "must be finite and non-negative"));
                }
            }
            if d.gear_ratio == 0.0 {
                return Err(bad("gear_ratio", 0.0, "must be positive"));
            }
            if d.stiction_positive < d.coulomb_positive {
                return Err(bad("stiction_positive", d.stiction_positive, "must be at least coulomb_positive"));
            }
            if d.stiction_negative < d.coulomb_negative {
                return Err(bad("stiction_negative", d.stiction_negative, "must be at least coulomb_negative"));
            }
            if d.current_limit.is_nan() || d.current_limit <= 0.0 {
                return Err(bad("current_limit", d.current_limit, "must be positive (infinite for none)"));
            }
            if d.no_load_speed.is_nan() || d.no_load_speed <= 0.0 {
                return Err(bad("no_load_speed", d.no_load_speed, "must be positive (infinite for none)"));
            }
        }
        check_inertia(&self.payload).map_err(|(quantity, value, reason)| ModelError::InvalidParameter {
            joint: usize::MAX,
            name: "payload".into(),
            quantity,
            value,
            reason,
        })?;
        for v in self.gravity.iter() {
            if !v.is_finite() {
                return Err(ModelError::InvalidParameter {
                    joint: usize::MAX,
                    name: "gravity".into(),
                    quantity: "gravity",
                    value: *v,
                    reason: "must be finite",
                });
            }
        }
        Ok(())
    }

    /// Attach a load at the flange (replacing any earlier one); it takes effect in every
    /// computation from now on. Mass in kg, centre of mass in m and inertia about it in kg·m²,
    /// both in the flange frame.
    pub fn set_payload(&mut self, payload: Payload) -> Result<(), ModelError> {
        check_inertia(&payload).map_err(|(quantity, value, reason)| ModelError::InvalidParameter {
            joint: usize::MAX,
            name: "payload".into(),
            quantity,
            value,
            reason,
        })?;
        self.payload = payload;
        Ok(())
    }

    /// The same arm with every drive made ideal (no rotor inertia, no friction, no limits, no
    /// brake, no backlash): what the rigid-body terms alone describe.
    pub fn rigid_body_only(&self) -> Self {
        let mut m = self.clone();
        for j in &mut m.joints {
            j.drive = Drive::ideal();
        }
        m
    }
}

fn check_inertia(b: &Inertia) -> Result<(), (&'static str, f64, &'static str)> {
    if !b.mass.is_finite() || b.mass < 0.0 {
        return Err(("mass", b.mass, "must be finite and non-negative"));
    }
    for v in b.com.iter() {
        if !v.is_finite() {
            return Err(("centre of mass", *v, "must be finite"));
        }
    }
    for v in b.inertia.iter() {
        if !v.is_finite() {
            return Err(("inertia", *v, "must be finite"));
        }
    }
    if (b.inertia - b.inertia.transpose()).abs().max() > 1e-9 * (1.0 + b.inertia.abs().max()) {
        return Err(("inertia", b.inertia[(0, 1)] - b.inertia[(1, 0)], "must be symmetric"));
    }
    let eig = b.inertia.symmetric_eigenvalues();
    let scale = 1e-12 * (1.0 + b.inertia.abs().max());
    for e in eig.iter() {
        if *e < -scale {
            return Err(("inertia", *e, "must be positive semi-definite"));
        }
    }
    // The triangle inequality on principal moments is not enforced: published tables (Corke's
    // PUMA 560 link 1, inertia only about one axis) break it and still describe the dynamics
    // of the chain correctly.
    Ok(())
}
