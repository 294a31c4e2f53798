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

use crate::MAX_DOF;
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, UnitVector3, Vector3};

/// Errors in building or changing a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A number of one joint's description is NaN, infinite, or outside the range it must lie
    /// in.
    #[error("joint {joint} ({name}): {quantity} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Index of the joint (0-based) the value belongs to.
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
    /// A number of the arm as a whole (not of one joint) is invalid: of the payload, the
    /// gravity vector or the flange transform.
    #[error("{part}: {quantity} = {value} is invalid: {reason}")]
    InvalidArmParameter {
        /// `"payload"`, `"gravity"` or `"flange"`.
        part: &'static str,
        /// Which quantity is wrong.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The model has no joints, or more than [`MAX_DOF`](crate::MAX_DOF).
    #[error("an arm needs between 1 and {max} joints, got {got}")]
    JointCount {
        /// Number of joints given.
        got: usize,
        /// The largest number supported.
        max: usize,
    },
    /// A table given to [`ArmModel::from_dh`] does not have one entry per DH row.
    #[error("{table}: {got} entries for {expected} DH rows (one per row is needed)")]
    TableLength {
        /// Which table: `"links"`, `"ranges"` or `"drives"`.
        table: &'static str,
        /// Rows of the DH table.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A joint index past the arm's joints.
    #[error("joint {joint} does not exist: the arm has {dof} joints")]
    NoSuchJoint {
        /// The index given.
        joint: usize,
        /// Joints of the arm.
        dof: usize,
    },
    /// A named frame is invalid: no name, a name taken, a joint the arm does not have, or a
    /// placement that is not finite.
    #[error("frame '{name}': {reason}")]
    InvalidFrame {
        /// The frame's name.
        name: String,
        /// Why it is refused.
        reason: String,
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
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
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
            return Self {
                mass: 0.0,
                com: Vector3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |body: &Inertia| {
            let d = body.com - c;
            body.inertia + body.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Self {
            mass: m,
            com: c,
            inertia: shift(self) + shift(other),
        }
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

fn infinite() -> f64 {
    f64::INFINITY
}

// JSON has no infinity (serde_json writes it as null): an unlimited speed is left out instead
fn is_infinite(v: &f64) -> bool {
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

/// A named frame fixed to the arm: to its base, or to a joint's moving frame. A URDF's links
/// are kept as frames (a `flange`, a `tool0`, a camera, the links themselves), as Pinocchio
/// keeps them; [`kinematics::frame_pose`](super::kinematics::frame_pose) and
/// [`kinematics::frame_jacobian`](super::kinematics::frame_jacobian) take a frame by name.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Frame {
    /// Its name (unique in the model).
    pub name: String,
    /// The joint (0-based) whose moving frame carries it, or `None` for the base.
    pub joint: Option<usize>,
    /// Fixed transform from that frame to this one (m, rad).
    pub placement: Isometry3<f64>,
}

/// The URDF an arm was read from ([`ArmModel::urdf_source`]): its text as given, and its tree of
/// links, each of which is one of the model's [`frames`](ArmModel::frames). A run log carries
/// this text as the arm's description and the link poses in these links' names, so a viewer
/// draws the user's own arm.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UrdfSource {
    text: String,
    root: String,
    parents: Vec<(String, String)>,
}

impl UrdfSource {
    /// The URDF text, as it was given.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The root link (the one that is no joint's child).
    pub fn root(&self) -> &str {
        &self.root
    }

    /// Every other link with its parent link (`(child, parent)`), in the URDF's joint order.
    pub fn parents(&self) -> &[(String, String)] {
        &self.parents
    }
}

/// An arm: a serial chain of joints from a fixed base to a flange.
///
/// Every way to build or change one checks what it is given ([`ArmModel::validate`]'s rules),
/// so a model always holds between 1 and [`MAX_DOF`](crate::MAX_DOF) valid joints, a finite
/// flange, a finite gravity and a physical payload: the kinematics and dynamics never meet a
/// model they cannot compute with. Read its parts through the accessors; change them through the
/// checked setters ([`ArmModel::set_drive`], [`ArmModel::set_joint_range`],
/// [`ArmModel::set_link`], [`ArmModel::set_payload`], [`ArmModel::set_gravity`]). Deserialising
/// one validates it too.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "UncheckedArmModel")]
pub struct ArmModel {
    /// Name of the model, for messages and logs.
    pub name: String,
    joints: Vec<Joint>,
    flange: Isometry3<f64>,
    gravity: Vector3<f64>,
    payload: Payload,
    dh: Option<(DhConvention, Vec<DhLink>)>,
    frames: Vec<Frame>,
    locked_joints: Vec<String>,
    urdf_source: Option<UrdfSource>,
}

/// The serialised form of an [`ArmModel`], validated on the way in.
#[derive(serde::Deserialize)]
struct UncheckedArmModel {
    name: String,
    joints: Vec<Joint>,
    flange: Isometry3<f64>,
    gravity: Vector3<f64>,
    payload: Payload,
    dh: Option<(DhConvention, Vec<DhLink>)>,
    #[serde(default)]
    frames: Vec<Frame>,
    #[serde(default)]
    locked_joints: Vec<String>,
    #[serde(default)]
    urdf_source: Option<UrdfSource>,
}

impl TryFrom<UncheckedArmModel> for ArmModel {
    type Error = ModelError;
    fn try_from(u: UncheckedArmModel) -> Result<Self, ModelError> {
        let model = ArmModel {
            name: u.name,
            joints: u.joints,
            flange: u.flange,
            gravity: u.gravity,
            payload: u.payload,
            dh: u.dh,
            frames: u.frames,
            locked_joints: u.locked_joints,
            urdf_source: u.urdf_source,
        };
        model.validate()?;
        Ok(model)
    }
}

/// Rotation by `angle` (rad) about x.
fn rot_x(angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle),
    )
}

/// Rotation by `angle` (rad) about z.
fn rot_z(angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle),
    )
}

fn trans(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

impl ArmModel {
    /// Standard gravity, pointing down the base frame's z axis, m/s².
    pub const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

    /// A model of the serial chain `joints` (base to flange), with `flange` the fixed transform
    /// from the last joint's moving frame to the flange (m, rad) and `gravity` the gravity
    /// acceleration in the base frame (m/s², e.g. [`ArmModel::GRAVITY`]); no payload. Refused,
    /// naming the joint and the quantity, unless every number passes [`ArmModel::validate`].
    pub fn new(
        name: &str,
        joints: Vec<Joint>,
        flange: Isometry3<f64>,
        gravity: Vector3<f64>,
    ) -> Result<Self, ModelError> {
        let model = Self {
            name: name.into(),
            joints,
            flange,
            gravity,
            payload: Inertia::zero(),
            dh: None,
            frames: Vec::new(),
            locked_joints: Vec::new(),
            urdf_source: None,
        };
        model.validate()?;
        Ok(model)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints from base to flange.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Fixed transform from the last joint's moving frame to the flange (m, rad).
    pub fn flange(&self) -> &Isometry3<f64> {
        &self.flange
    }

    /// Gravity acceleration in the base frame, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The load held at the flange, in the flange frame (mass kg, centre of mass m, inertia
    /// about it kg·m²); zero mass for none.
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// The DH convention and table the model was built from, when it was built from one.
    pub fn dh(&self) -> Option<(DhConvention, &[DhLink])> {
        self.dh.as_ref().map(|(c, t)| (*c, t.as_slice()))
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
        if n == 0 || n > MAX_DOF {
            return Err(ModelError::JointCount {
                got: n,
                max: MAX_DOF,
            });
        }
        for (table, got) in [
            ("links", links.len()),
            ("ranges", ranges.len()),
            ("drives", drives.len()),
        ] {
            if got != n {
                return Err(ModelError::TableLength {
                    table,
                    expected: n,
                    got,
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
                    let mut placement = rot_x(r.alpha)
                        * trans(r.a, 0.0, 0.0)
                        * rot_z(r.theta)
                        * trans(0.0, 0.0, r.d);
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
            frames: Vec::new(),
            locked_joints: Vec::new(),
            urdf_source: None,
        };
        model.validate()?;
        Ok(model)
    }

    /// Check every number of the model: between 1 and [`MAX_DOF`](crate::MAX_DOF) joints, each
    /// joint valid ([`Joint::validate`]), the flange transform and gravity finite, the payload
    /// physical (finite, mass ≥ 0, inertia symmetric and positive semi-definite, within the scale of arms: [`MAX_MASS`], [`MAX_COM_DISTANCE`], [`MAX_INERTIA`]). Every
    /// constructor and setter applies these rules, so a model that exists passes them; this is
    /// for callers who want to say so.
    pub fn validate(&self) -> Result<(), ModelError> {
        let n = self.joints.len();
        if n == 0 || n > MAX_DOF {
            return Err(ModelError::JointCount {
                got: n,
                max: MAX_DOF,
            });
        }
        for (i, j) in self.joints.iter().enumerate() {
            j.validate(i)?;
        }
        check_pose(&self.flange).map_err(|(value, reason)| ModelError::InvalidArmParameter {
            part: "flange",
            quantity: "transform",
            value,
            reason,
        })?;
        check_payload(&self.payload)?;
        check_gravity(&self.gravity)?;
        for (k, f) in self.frames.iter().enumerate() {
            check_frame(f, n, &self.frames[..k])?;
        }
        if let Some(src) = &self.urdf_source {
            self.check_urdf_source(src)?;
        }
        Ok(())
    }

    /// The source's tree names frames of this model: every link once, each parent a link.
    fn check_urdf_source(&self, src: &UrdfSource) -> Result<(), ModelError> {
        let bad = |name: &str, reason: &str| ModelError::InvalidFrame {
            name: name.into(),
            reason: format!("in the URDF source's tree: {reason}"),
        };
        let mut seen = std::collections::HashSet::new();
        for name in std::iter::once(&src.root).chain(src.parents.iter().map(|(c, _)| c)) {
            if self.frame(name).is_none() {
                return Err(bad(name, "no frame of the model has this name"));
            }
            if !seen.insert(name.as_str()) {
                return Err(bad(name, "the link is given twice"));
            }
        }
        match src.parents.iter().find(|(_, p)| !seen.contains(p.as_str())) {
            Some((c, _)) => Err(bad(c, "its parent is not a link of the tree")),
            None => Ok(()),
        }
    }

    /// The named frames fixed to the arm (a URDF's links; none for the built-in arms).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame called `name`, if the model has one.
    pub fn frame(&self, name: &str) -> Option<&Frame> {
        self.frames.iter().find(|f| f.name == name)
    }

    /// Add a named frame; refused (the model unchanged) when the name is empty or taken, the
    /// joint does not exist, or the placement is not finite.
    pub fn add_frame(&mut self, frame: Frame) -> Result<(), ModelError> {
        check_frame(&frame, self.joints.len(), &self.frames)?;
        self.frames.push(frame);
        Ok(())
    }

    /// Joints of the description that are not joints of this model: the moving joints of
    /// branches off the chain (a gripper's fingers), locked at their zero position, their links'
    /// mass lumped into the link they hang from (a URDF loaded with a named tip link).
    pub fn locked_joints(&self) -> &[String] {
        &self.locked_joints
    }

    pub(crate) fn set_locked_joints(&mut self, names: Vec<String>) {
        self.locked_joints = names;
    }

    /// The URDF the model was read from, if it was ([`ArmModel::from_urdf_str`] and the like):
    /// its text and its tree of links. `None` for the built-in and DH arms.
    pub fn urdf_source(&self) -> Option<&UrdfSource> {
        self.urdf_source.as_ref()
    }

    /// Record the URDF the model was read from; refused (the model unchanged) unless every link
    /// it names is one of the model's frames.
    pub(crate) fn set_urdf_source(
        &mut self,
        text: String,
        root: String,
        parents: Vec<(String, String)>,
    ) -> Result<(), ModelError> {
        let src = UrdfSource {
            text,
            root,
            parents,
        };
        self.check_urdf_source(&src)?;
        self.urdf_source = Some(src);
        Ok(())
    }

    /// Index `joint` if the arm has it.
    fn joint_index(&self, joint: usize) -> Result<usize, ModelError> {
        if joint < self.joints.len() {
            Ok(joint)
        } else {
            Err(ModelError::NoSuchJoint {
                joint,
                dof: self.joints.len(),
            })
        }
    }

    /// Change one joint through `change`, keeping the change only if the joint stays valid.
    fn change_joint(
        &mut self,
        joint: usize,
        change: impl FnOnce(&mut Joint),
    ) -> Result<(), ModelError> {
        let i = self.joint_index(joint)?;
        let mut j = self.joints[i].clone();
        change(&mut j);
        j.validate(i)?;
        self.joints[i] = j;
        Ok(())
    }

    /// Replace joint `joint`'s drive train (units as [`Drive`] says); refused, and the model
    /// left as it was, when a value is invalid or there is no such joint.
    pub fn set_drive(&mut self, joint: usize, drive: Drive) -> Result<(), ModelError> {
        self.change_joint(joint, |j| j.drive = drive)
    }

    /// Set joint `joint`'s allowed range to `[min, max]` (rad, or m for a prismatic joint; ±∞
    /// for none); refused, and the model left as it was, when `min > max`, either is NaN, or
    /// there is no such joint.
    pub fn set_joint_range(&mut self, joint: usize, min: f64, max: f64) -> Result<(), ModelError> {
        self.change_joint(joint, |j| {
            j.min_position = min;
            j.max_position = max;
        })
    }

    /// Replace the mass properties of the link joint `joint` moves (in the joint's moving
    /// frame: mass kg, centre of mass m, inertia about it kg·m²); refused, and the model left
    /// as it was, when they are not physical or there is no such joint.
    pub fn set_link(&mut self, joint: usize, link: Inertia) -> Result<(), ModelError> {
        self.change_joint(joint, |j| j.link = link)
    }

    /// Set every joint's total gear play to `gap` (rad, or m for a prismatic joint; 0 for none);
    /// refused, and the model left as it was, when `gap` is negative or not finite.
    pub fn set_backlash(&mut self, gap: f64) -> Result<(), ModelError> {
        let mut joints = self.joints.clone();
        for (i, j) in joints.iter_mut().enumerate() {
            j.drive.backlash = gap;
            j.validate(i)?;
        }
        self.joints = joints;
        Ok(())
    }

    /// Set the gravity acceleration in the base frame, m/s²; refused when not finite.
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<(), ModelError> {
        check_gravity(&gravity)?;
        self.gravity = gravity;
        Ok(())
    }

    /// Attach a load at the flange (replacing any earlier one); it takes effect in every
    /// computation from now on. Mass in kg, centre of mass in m and inertia about it in kg·m²,
    /// both in the flange frame. [`Payload::zero`] removes it.
    pub fn set_payload(&mut self, payload: Payload) -> Result<(), ModelError> {
        check_payload(&payload)?;
        self.payload = payload;
        Ok(())
    }

    /// Take the load off the flange (nothing to check: no payload is always valid).
    pub(crate) fn clear_payload(&mut self) {
        self.payload = Payload::zero();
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

impl Joint {
    /// Check every number of this joint, reporting it as joint `index`: the link's mass
    /// properties physical (finite, mass ≥ 0, inertia symmetric and positive semi-definite, within the scale of arms: [`MAX_MASS`], [`MAX_COM_DISTANCE`], [`MAX_INERTIA`]),
    /// the placement finite, the range ordered and not NaN, the drive's parameters finite and
    /// non-negative (gear ratio positive, breakaway at least Coulomb, current limit and no-load
    /// speed positive or infinite).
    pub fn validate(&self, index: usize) -> Result<(), ModelError> {
        let j = self;
        let bad = |quantity: &'static str, value: f64, reason: &'static str| {
            ModelError::InvalidParameter {
                joint: index,
                name: j.name.clone(),
                quantity,
                value,
                reason,
            }
        };
        check_inertia(&j.link).map_err(|(q, v, r)| bad(q, v, r))?;
        check_pose(&j.placement).map_err(|(v, reason)| bad("placement", v, reason))?;
        if j.min_position.is_nan() || j.max_position.is_nan() {
            return Err(bad("position range", f64::NAN, "must not be NaN"));
        }
        if j.min_position > j.max_position {
            return Err(bad(
                "min_position",
                j.min_position,
                "must not exceed max_position",
            ));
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
            return Err(bad(
                "stiction_positive",
                d.stiction_positive,
                "must be at least coulomb_positive",
            ));
        }
        if d.stiction_negative < d.coulomb_negative {
            return Err(bad(
                "stiction_negative",
                d.stiction_negative,
                "must be at least coulomb_negative",
            ));
        }
        if d.current_limit.is_nan() || d.current_limit <= 0.0 {
            return Err(bad(
                "current_limit",
                d.current_limit,
                "must be positive (infinite for none)",
            ));
        }
        if d.no_load_speed.is_nan() || d.no_load_speed <= 0.0 {
            return Err(bad(
                "no_load_speed",
                d.no_load_speed,
                "must be positive (infinite for none)",
            ));
        }
        if d.max_speed.is_nan() || d.max_speed <= 0.0 {
            return Err(bad(
                "max_speed",
                d.max_speed,
                "must be positive (infinite for none)",
            ));
        }
        Ok(())
    }
}

/// The first non-finite number of a transform, if any.
fn check_frame(f: &Frame, dof: usize, others: &[Frame]) -> Result<(), ModelError> {
    let bad = |reason: String| ModelError::InvalidFrame {
        name: f.name.clone(),
        reason,
    };
    if f.name.is_empty() {
        return Err(bad("a frame needs a name".into()));
    }
    if others.iter().any(|o| o.name == f.name) {
        return Err(bad("another frame has this name".into()));
    }
    if let Some(j) = f.joint {
        if j >= dof {
            return Err(bad(format!(
                "it is fixed to joint {j}, but the arm has {dof} joints"
            )));
        }
    }
    check_pose(&f.placement).map_err(|(v, reason)| bad(format!("placement holds {v}: {reason}")))
}

/// A pose's numbers finite, its offset within [`MAX_COM_DISTANCE`] (m) on each axis: the value
/// at fault and why.
fn check_pose(p: &Isometry3<f64>) -> Result<(), (f64, &'static str)> {
    if let Some(v) = p
        .translation
        .vector
        .iter()
        .chain(p.rotation.coords.iter())
        .find(|v| !v.is_finite())
    {
        return Err((*v, "must be finite"));
    }
    match p
        .translation
        .vector
        .iter()
        .find(|v| v.abs() > MAX_COM_DISTANCE)
    {
        Some(v) => Err((*v, "must lie within 100 m on each axis (the scale of arms)")),
        None => Ok(()),
    }
}

fn check_payload(p: &Payload) -> Result<(), ModelError> {
    check_inertia(p).map_err(
        |(quantity, value, reason)| ModelError::InvalidArmParameter {
            part: "payload",
            quantity,
            value,
            reason,
        },
    )
}

fn check_gravity(g: &Vector3<f64>) -> Result<(), ModelError> {
    match g.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(ModelError::InvalidArmParameter {
            part: "gravity",
            quantity: "gravity",
            value: *v,
            reason: "must be finite",
        }),
        None => Ok(()),
    }
}

/// Heaviest link or payload a model takes, kg: ten tonnes, beyond any arm's. Past the scale
/// of arms, inertias dwarf the rotors' by so much that the mass matrix cannot be factored in
/// f64 (a payload of 1e100 kg·m² made the plant's step fail on rounding).
pub const MAX_MASS: f64 = 1e4;
/// Farthest a link's or payload's centre of mass may lie from its frame, m.
pub const MAX_COM_DISTANCE: f64 = 100.0;
/// Largest entry of a link's or payload's inertia tensor, kg·m².
pub const MAX_INERTIA: f64 = 1e4;

fn check_inertia(b: &Inertia) -> Result<(), (&'static str, f64, &'static str)> {
    if !b.mass.is_finite() || b.mass < 0.0 {
        return Err(("mass", b.mass, "must be finite and non-negative"));
    }
    if b.mass > MAX_MASS {
        return Err((
            "mass",
            b.mass,
            "is beyond the scale of an arm (at most 1e4 kg)",
        ));
    }
    for v in b.com.iter() {
        if !v.is_finite() {
            return Err(("centre of mass", *v, "must be finite"));
        }
        if v.abs() > MAX_COM_DISTANCE {
            return Err((
                "centre of mass",
                *v,
                "is beyond the scale of an arm (at most 100 m from its frame)",
            ));
        }
    }
    for v in b.inertia.iter() {
        if !v.is_finite() {
            return Err(("inertia", *v, "must be finite"));
        }
        if v.abs() > MAX_INERTIA {
            return Err((
                "inertia",
                *v,
                "is beyond the scale of an arm (entries at most 1e4 kg·m²)",
            ));
        }
    }
    if (b.inertia - b.inertia.transpose()).abs().max() > 1e-9 * (1.0 + b.inertia.abs().max()) {
        return Err((
            "inertia",
            b.inertia[(0, 1)] - b.inertia[(1, 0)],
            "must be symmetric",
        ));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(i: usize) -> Joint {
        Joint {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            placement: Isometry3::translation(0.0, 0.0, 0.1),
            axis: Vector3::y_axis(),
            link: Inertia::from_components(
                1.0,
                [0.05, 0.0, 0.0],
                [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
            ),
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
}
