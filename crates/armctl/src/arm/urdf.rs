//! Building an [`ArmModel`] from a URDF description.
//!
//! The model is the serial chain from the root link (the one link that is no joint's child) to a
//! tip link, named by the caller or found: from the root, the chain follows the one child joint
//! that leads to moving joints, until no moving joint is left below; its tip is then the single
//! leaf of the fixed frames hanging there (a `flange` then a `tool0`, as published arm URDFs
//! end), or the last link itself where several fixed frames hang from it. Fixed frames anywhere
//! else (a base frame, a camera) do not make the chain ambiguous. Where two children lead to
//! moving joints (a gripper's two fingers), the tree branches: the caller must name the tip,
//! and the moving joints off the chain are then locked at their zero position, their links'
//! mass lumped into the link they hang from (as Pinocchio's reduced models do), and named in
//! [`ArmModel::locked_joints`].
//!
//! * **Every link is kept as a named frame** ([`ArmModel::frames`]) on the body that carries it
//!   (the base, or a joint's moving frame), at its zero position if it hangs off the chain:
//!   [`frame_pose`](super::kinematics::frame_pose), [`frame_jacobian`](super::kinematics::frame_jacobian)
//!   and the controller's `move_to_frame_pose` take a frame by name.
//! * **The text and its tree of links are kept** ([`ArmModel::urdf_source`]): a run log's
//!   MCAP file carries the user's own URDF and the link poses in its links' names.
//! * `revolute` and `prismatic` joints become model joints with range `[lower, upper]` (rad or
//!   m); both need a `<limit>` with finite `lower` and `upper`. `continuous` joints are revolute
//!   with an unbounded range (±∞). `fixed` joints are merged: the child link's mass properties
//!   join those of the body before it. `floating`, `planar` and `spherical` joints on the chain,
//!   and `<mimic>` on a chain joint, are refused.
//! * A joint's `<origin xyz rpy>` is its placement (rpy as URDF defines it: `Rz(y)·Ry(p)·Rx(r)`,
//!   about fixed axes), `<axis xyz>` (normalised; a zero axis is refused) its axis, in the joint
//!   frame, so any direction works.
//! * A link's `<inertial>` (origin xyz rpy, mass, inertia tensor about the centre of mass in the
//!   inertial frame) is moved into the joint's moving frame. **A link without `<inertial>` is
//!   massless** (as urdfdom reads it); the base link's mass is not used (the base does not move).
//! * Links off the chain (a camera on a fixed joint, fingers of a gripper) are merged rigidly
//!   into the chain link they hang from, taken at their zero joint positions (the moving joints
//!   among them are named in [`ArmModel::locked_joints`]).
//! * The flange is the tip link's frame (fixed joints after the last moving joint, e.g. a
//!   `tool0`, give its offset).
//! * The drive of each joint is a direct drive (gear ratio 1, torque constant 1 N·m/A or N/A)
//!   whose current limit is `<limit effort>` — so the stall torque (force) is `effort` N·m (N) —
//!   and whose rated top speed ([`Drive::max_speed`]) is `<limit velocity>` rad/s (m/s): with
//!   the range, these are the limits a controller takes by default. URDF gives no motor model,
//!   so there is no back-EMF (the no-load speed is infinite). `effort` or `velocity` of 0 (or
//!   absent) mean no limit. `<dynamics damping friction>` gives viscous (N·m·s/rad) and
//!   Coulomb (N·m) friction, with breakaway friction equal to Coulomb. No rotor inertia, brake or
//!   backlash: URDF has none.
//!
//! Every failure is a [`ModelError::Urdf`] naming the element (joint, link or `robot`) at fault.

use super::model::{ArmModel, Drive, Frame, Inertia, Joint, JointKind, ModelError};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;
use urdf_rs::JointType;

fn err(element: impl Into<String>, reason: impl Into<String>) -> ModelError {
    ModelError::Urdf {
        element: element.into(),
        reason: reason.into(),
    }
}

fn pose(p: &urdf_rs::Pose, element: &str) -> Result<Isometry3<f64>, ModelError> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    if [x, y, z, r, pi, ya].iter().any(|v| !v.is_finite()) {
        return Err(err(element, "origin xyz/rpy must be finite"));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    ))
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia, ModelError> {
    let i = &link.inertial;
    let t = &i.inertia;
    let body = Inertia {
        mass: i.mass.value,
        com: Vector3::zeros(),
        inertia: Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        ),
    };
    if !body.mass.is_finite() || body.mass < 0.0 {
        return Err(err(
            &link.name,
            format!(
                "inertial mass {} must be finite and non-negative",
                body.mass
            ),
        ));
    }
    if body.inertia.iter().any(|v| !v.is_finite()) {
        return Err(err(&link.name, "inertia tensor must be finite"));
    }
    Ok(body.transformed(&pose(&i.origin, &link.name)?))
}

impl ArmModel {
    /// Build a model from URDF text; the tip is the tree's single leaf link. What is read and
    /// how is in [`crate::arm::urdf`]; SI units.
    pub fn from_urdf_str(xml: &str) -> Result<Self, ModelError> {
        Self::from_urdf_str_with_tip(xml, None)
    }

    /// Build a model from URDF text, for the chain from the root to `tip_link` (the single leaf
    /// when `None`).
    pub fn from_urdf_str_with_tip(xml: &str, tip_link: Option<&str>) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(xml)
            .map_err(|e| err("robot", format!("malformed URDF: {e}")))?;
        build(&robot, tip_link, xml)
    }

    /// Build a model from a URDF file; the tip is the tree's single leaf link.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        Self::from_urdf_file_with_tip(path, None)
    }

    /// Build a model from a URDF file, for the chain from the root to `tip_link` (the single
    /// leaf when `None`).
    pub fn from_urdf_file_with_tip(
        path: impl AsRef<Path>,
        tip_link: Option<&str>,
    ) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path)
            .map_err(|e| err(path.display().to_string(), format!("cannot read: {e}")))?;
        Self::from_urdf_str_with_tip(&xml, tip_link)
    }
}

fn build(
    robot: &urdf_rs::Robot,
    tip_link: Option<&str>,
    xml: &str,
) -> Result<ArmModel, ModelError> {
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    if links.len() != robot.links.len() {
        return Err(err("robot", "two links share a name"));
    }
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        for l in [&j.parent.link, &j.child.link] {
            if !links.contains_key(l.as_str()) {
                return Err(err(
                    &j.name,
                    format!("refers to link '{l}', which does not exist"),
                ));
            }
        }
        if parent_joint.insert(j.child.link.as_str(), j).is_some() {
            return Err(err(
                &j.child.link,
                "is the child of two joints (not a tree)",
            ));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_joint.contains_key(l))
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(err("robot", "no root link (the joints form a loop)")),
        many => {
            return Err(err(
                "robot",
                format!("several root links: {}", many.join(", ")),
            ))
        }
    };
    let tip = match tip_link {
        Some(t) => {
            if !links.contains_key(t) {
                return Err(err(t, "tip link does not exist"));
            }
            t
        }
        None => default_tip(root, &children)?,
    };
    // The chain, root to tip.
    let mut path: Vec<&urdf_rs::Joint> = Vec::new();
    let mut at = tip;
    while at != root {
        let j = parent_joint[at];
        path.push(j);
        at = j.parent.link.as_str();
        if path.len() > robot.joints.len() {
            return Err(err("robot", "the joints form a loop"));
        }
    }
    path.reverse();
    let on_path: std::collections::HashSet<&str> = path.iter().map(|j| j.name.as_str()).collect();

    let mut joints: Vec<Joint> = Vec::new();
    // Transform from the current body's frame (the base, or the last moving joint's moving
    // frame) to the current link's frame.
    let mut pending = Isometry3::identity();
    let mut body = Inertia::zero(); // mass gathered for the current body (discarded for the base)
                                    // every link becomes a named frame on the body that carries it; off-chain moving joints are
                                    // locked at zero
    let mut frames: Vec<Frame> = Vec::new();
    let mut locked: Vec<String> = Vec::new();
    let mut merge_link = |name: &str,
                          to_body: &Isometry3<f64>,
                          body: &mut Inertia,
                          carrier: Option<usize>|
     -> Result<(), ModelError> {
        *body = body.combined(&link_inertia(links[name])?.transformed(to_body));
        frames.push(Frame {
            name: name.to_string(),
            joint: carrier,
            placement: *to_body,
        });
        let mut off = OffChain {
            links: &links,
            children: &children,
            on_path: &on_path,
            carrier,
            frames: &mut frames,
            locked: &mut locked,
        };
        off.merge(name, to_body, body)
    };
    merge_link(root, &pending, &mut body, None)?;
    for j in &path {
        if j.mimic.is_some() {
            return Err(err(&j.name, "mimic joints are not supported"));
        }
        let origin = pose(&j.origin, &j.name)?;
        let kind = match j.joint_type {
            JointType::Fixed => {
                pending *= origin;
                merge_link(&j.child.link, &pending, &mut body, joints.len().checked_sub(1))?;
                continue;
            }
            JointType::Revolute | JointType::Continuous => JointKind::Revolute,
            JointType::Prismatic => JointKind::Prismatic,
            ref other => return Err(err(&j.name, format!("{other:?} joints are not supported (a serial arm needs revolute, continuous, prismatic or fixed)"))),
        };
        // The body so far is complete: it belongs to the previous moving joint (or the base).
        if let Some(prev) = joints.last_mut() {
            prev.link = body;
        }
        let axis = Vector3::from(j.axis.xyz.0);
        if !axis.iter().all(|v| v.is_finite()) || axis.norm() < 1e-12 {
            return Err(err(&j.name, "axis must be a finite non-zero vector"));
        }
        let (lo, hi) = if j.joint_type == JointType::Continuous {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            let l = &j.limit;
            if *l == urdf_rs::JointLimit::default() {
                return Err(err(
                    &j.name,
                    "a revolute or prismatic joint needs <limit lower upper>",
                ));
            }
            if !l.lower.is_finite() || !l.upper.is_finite() {
                return Err(err(&j.name, "limit lower and upper must be given and finite (use a continuous joint for no range)"));
            }
            if l.lower > l.upper {
                return Err(err(
                    &j.name,
                    format!("limit lower {} exceeds upper {}", l.lower, l.upper),
                ));
            }
            (l.lower, l.upper)
        };
        let l = &j.limit;
        let positive_or_inf = |v: f64, what: &str| -> Result<f64, ModelError> {
            if v.is_nan() || v < 0.0 {
                Err(err(
                    &j.name,
                    format!("limit {what} = {v} must be non-negative"),
                ))
            } else if v == 0.0 {
                Ok(f64::INFINITY)
            } else {
                Ok(v)
            }
        };
        let (damping, friction) = j
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        if !(damping.is_finite() && damping >= 0.0 && friction.is_finite() && friction >= 0.0) {
            return Err(err(
                &j.name,
                "dynamics damping and friction must be finite and non-negative",
            ));
        }
        let drive = Drive {
            viscous: damping,
            coulomb_positive: friction,
            coulomb_negative: friction,
            stiction_positive: friction,
            stiction_negative: friction,
            current_limit: positive_or_inf(l.effort, "effort")?,
            max_speed: positive_or_inf(l.velocity, "velocity")?,
            ..Drive::ideal()
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            placement: pending * origin,
            axis: Unit::new_normalize(axis),
            link: Inertia::zero(),
            min_position: lo,
            max_position: hi,
            drive,
        });
        pending = Isometry3::identity();
        body = Inertia::zero();
        merge_link(&j.child.link, &pending, &mut body, Some(joints.len() - 1))?;
    }
    match joints.last_mut() {
        Some(last) => last.link = body,
        None => {
            return Err(err(
                "robot",
                format!("no moving joint between '{root}' and '{tip}'"),
            ))
        }
    }
    if joints.len() > crate::MAX_DOF {
        return Err(ModelError::JointCount {
            got: joints.len(),
            max: crate::MAX_DOF,
        });
    }
    let mut model = ArmModel::new(&robot.name, joints, pending, ArmModel::GRAVITY)?;
    for f in frames {
        model.add_frame(f)?;
    }
    model.set_locked_joints(locked);
    let parents = robot
        .joints
        .iter()
        .map(|j| (j.child.link.clone(), j.parent.link.clone()))
        .collect();
    model.set_urdf_source(xml.to_string(), root.to_string(), parents)?;
    Ok(model)
}

/// Whether the subtree below `link` holds a joint that moves.
fn has_moving(link: &str, children: &HashMap<&str, Vec<&urdf_rs::Joint>>) -> bool {
    children.get(link).is_some_and(|js| {
        js.iter()
            .any(|j| j.joint_type != JointType::Fixed || has_moving(&j.child.link, children))
    })
}

/// The tip of the chain when none is named: follow, from the root, the one child that leads to
/// moving joints; where two do, the tree branches and the caller must name the tip. Where none
/// does, the chain has ended: its tip is the single leaf of the fixed frames below (a flange
/// then a `tool0`), or the link itself where several fixed frames hang there.
fn default_tip<'a>(
    root: &'a str,
    children: &HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
) -> Result<&'a str, ModelError> {
    let mut at = root;
    loop {
        let kids = children.get(at).map(Vec::as_slice).unwrap_or(&[]);
        let moving: Vec<&urdf_rs::Joint> = kids
            .iter()
            .copied()
            .filter(|j| j.joint_type != JointType::Fixed || has_moving(&j.child.link, children))
            .collect();
        match moving.as_slice() {
            [] => break,
            [j] => at = j.child.link.as_str(),
            many => {
                let names: Vec<&str> = many.iter().map(|j| j.name.as_str()).collect();
                return Err(err("robot", format!("the chain branches at link '{at}' into moving joints {}; name the tip link (the other branches are then locked at zero)", names.join(", "))));
            }
        }
    }
    // a fixed subtree: one leaf, or several
    let mut leaves = Vec::new();
    let mut stack = vec![at];
    while let Some(l) = stack.pop() {
        match children.get(l) {
            Some(js) if !js.is_empty() => stack.extend(js.iter().map(|j| j.child.link.as_str())),
            _ => leaves.push(l),
        }
    }
    Ok(if leaves.len() == 1 { leaves[0] } else { at })
}

/// What merging the subtrees off the chain needs, and what it records.
struct OffChain<'a, 'b> {
    links: &'b HashMap<&'a str, &'a urdf_rs::Link>,
    children: &'b HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    on_path: &'b std::collections::HashSet<&'a str>,
    /// The model joint whose moving frame carries the body (`None`: the base).
    carrier: Option<usize>,
    frames: &'b mut Vec<Frame>,
    locked: &'b mut Vec<String>,
}

impl OffChain<'_, '_> {
    /// Merge into `body` every subtree hanging from `link` by a joint not on the chain, at its
    /// zero position (a moving joint there is locked, and named in `locked`); each link becomes a
    /// frame on the body. `to_body` maps `link`'s frame into the body's.
    fn merge(
        &mut self,
        link: &str,
        to_body: &Isometry3<f64>,
        body: &mut Inertia,
    ) -> Result<(), ModelError> {
        let children = self.children;
        for j in children.get(link).map(Vec::as_slice).unwrap_or(&[]) {
            if self.on_path.contains(j.name.as_str()) {
                continue;
            }
            if j.joint_type != JointType::Fixed {
                self.locked.push(j.name.clone());
            }
            let t = to_body * pose(&j.origin, &j.name)?;
            *body =
                body.combined(&link_inertia(self.links[j.child.link.as_str()])?.transformed(&t));
            self.frames.push(Frame {
                name: j.child.link.clone(),
                joint: self.carrier,
                placement: t,
            });
            self.merge(&j.child.link, &t, body)?;
        }
        Ok(())
    }
}
