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

mod checks;
mod drive;
mod inertia;
#[cfg(test)]
mod tests;

use checks::{check_frame, check_gravity, check_payload, check_pose};
pub use drive::Drive;
pub use inertia::{Inertia, Payload, MAX_COM_DISTANCE, MAX_INERTIA, MAX_MASS};
