//! An arm written as a MuJoCo model (MJCF, MuJoCo's XML format), so that the same arm can be
//! simulated by MuJoCo and compared with armctl's own dynamics and plant.
//!
//! # How the arm maps to MJCF
//!
//! armctl keeps every joint in one general form, whichever way the arm was described (standard
//! or modified DH, URDF; see [`ArmModel`]): a fixed `placement` from the previous joint's
//! moving frame, an `axis` in the joint's frame, and the link's mass properties in the joint's
//! moving frame. That is exactly an MJCF body:
//!
//! * one `<body name="link{i+1}">` per joint, nested base to flange, with `pos` (m) and `quat`
//!   (w, x, y, z) the joint's placement (the first one's includes the arm's base);
//! * in it a `<joint>` named as the arm's joint, `type="hinge"` (revolute) or `"slide"`
//!   (prismatic), through the body origin along the joint's `axis`, with
//!   * `range` (rad or m) the joint's position limits (`limited="false"` when either is
//!     infinite),
//!   * `damping` the drive's viscous friction referred to the joint, `B·G²` (N·m·s/rad),
//!   * `armature` the rotor inertia seen at the joint, `J_m·G²` (kg·m², kg): MuJoCo adds it to
//!     the mass matrix's diagonal, as [`Drive::armature`](super::Drive::armature) says,
//!   * `frictionloss` the drive's Coulomb friction at the joint, `G·F_c` (N·m); MuJoCo has one
//!     level for both directions and no breakaway, so it is the mean of the drive's positive
//!     and negative Coulomb levels, and the stiction above them is lost;
//! * an `<inertial>` with the link's mass (kg), centre of mass (m) and its inertia about the
//!   centre of mass as principal moments (`diaginertia`, kg·m²) and axes (`quat`), all in the
//!   joint's moving frame;
//! * a visual-only capsule to the next joint (no contacts, no mass: `inertiafromgeom="false"`);
//! * after the last joint a `<site name="flange">` at the flange and, if there is a payload, a
//!   `<body name="payload">` there (welded to the last link: no joint) with the payload's mass,
//!   centre of mass and inertia in the flange frame;
//! * one torque `<motor>` per joint, named as the joint, `gear="1"`, with `ctrlrange` and
//!   `forcerange` ±the drive's stall torque `K_t·I_max·G` (N·m; unlimited for an ideal drive);
//! * `<option>` with the arm's gravity (m/s², base frame), a `timestep` (s) and MuJoCo's
//!   semi-implicit `Euler` integrator (the one nearest armctl's plant).
//!
//! MuJoCo has no backlash, no breakaway friction, no back-EMF (the torque available does not
//! fall with speed), no brakes, and no encoder or tachometer: a run in it lacks those effects of
//! armctl's [`sim`](crate::sim) plant.
//!
//! # Bodies MuJoCo refuses
//!
//! MuJoCo needs every body that moves to have a mass and principal moments of at least
//! `1e-15` (its `mjMINVAL`), and every body's principal moments to satisfy the triangle
//! inequality `A + B ≥ C`. Published tables break both (Corke's PUMA 560 link 1 is massless
//! with inertia about one axis only), and armctl takes them, because the joint-space dynamics of
//! a chain do not see every part of every link. So [`to_mjcf`] changes such a body only where
//! the change is invisible, and says so in a comment in the MJCF:
//!
//! * a link that only turns about one fixed direction (every revolute joint up to it parallel,
//!   as the first joint of any arm) feels only its moment about that direction: its inertia is
//!   replaced by that moment about every axis (exact);
//! * a link that turns about one fixed line only (every joint up to it revolute about the same
//!   line) feels no mass on that line: a massless one gets [`MIN_MASS`] at its joint's origin
//!   (exact);
//! * a link that only translates feels no rotational inertia: it is made isotropic enough
//!   (exact);
//! * otherwise a mass below [`MIN_MASS`] or a principal moment below [`MIN_INERTIA`] is raised
//!   to it, and a triangle inequality broken only by rounding (by less than `1e-12` of the
//!   largest moment) is restored by raising the smallest moment: changes of those orders, noted
//!   in the MJCF;
//! * a link that turns about several directions and whose inertia truly breaks the triangle
//!   inequality (Corke's PUMA 560 link 3, his Stanford arm's link 5) has no equivalent MJCF body: [`to_mjcf`] refuses
//!   it ([`MjcfError::Unrepresentable`]), and [`to_mjcf_with`] with
//!   [`MjcfOptions::repair_inertia`] raises its smallest principal moment by the deficit (a real
//!   change of the arm's dynamics, noted in the MJCF).
//!
//! The payload is treated as part of the last link's motion (it is welded to it), without the
//! mass and moment floors (MuJoCo takes a massless welded body).

use super::kinematics::{link_poses_and_axes, JointAxis};
use super::model::{ArmModel, Inertia, JointKind, ModelError, Payload};
use crate::MAX_DOF;
use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::fmt::Write as _;

/// Smallest mass, kg, [`to_mjcf`] gives a link (MuJoCo refuses a moving body below `1e-15`).
pub const MIN_MASS: f64 = 1e-14;

/// Smallest principal moment of inertia, kg·m², [`to_mjcf`] gives a link (MuJoCo refuses a
/// moving body below `1e-15`).
pub const MIN_INERTIA: f64 = 1e-14;

/// A triangle inequality broken by less than this fraction of the largest principal moment is
/// taken for rounding and restored.
const ROUNDING: f64 = 1e-12;

/// Why an arm could not be written as MJCF.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MjcfError {
    /// The payload given is not a physical body (negative mass, non-finite numbers, an inertia
    /// that is not symmetric positive semi-definite).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A body's inertia breaks the triangle inequality `A + B ≥ C` of its principal moments,
    /// which MuJoCo requires, and the body turns about more than one direction, so no MJCF body
    /// has the same joint-space dynamics.
    #[error(
        "{}: principal moments of inertia {moments:?} kg·m² about the centre of mass break A + B ≥ C by {deficit} kg·m²; MuJoCo refuses such a body and, \
         as it turns about more than one axis, no equivalent one exists (repair_inertia raises its smallest moment by the deficit, changing the arm's dynamics)",
        body_label(*joint, name)
    )]
    Unrepresentable {
        /// The joint (0-based) whose link it is; `None` for the payload.
        joint: Option<usize>,
        /// The joint's name (`"payload"` for the payload).
        name: String,
        /// The principal moments about the centre of mass, smallest first, kg·m².
        moments: [f64; 3],
        /// How far the largest exceeds the sum of the other two, kg·m².
        deficit: f64,
    },
    /// Two joints share a name; MJCF names must be unique.
    #[error(
        "joints {first} and {second} are both named {name:?}; MJCF joint names must be unique"
    )]
    DuplicateName {
        /// The first joint (0-based) with the name.
        first: usize,
        /// The second.
        second: usize,
        /// The name.
        name: String,
    },
    /// An option is out of range.
    #[error("{quantity} = {value} is invalid: {reason}")]
    InvalidOption {
        /// Which option.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
}

fn body_label(joint: Option<usize>, name: &str) -> String {
    match joint {
        Some(j) => format!("joint {j} ({name}): link"),
        None => "payload".to_string(),
    }
}

impl MjcfError {
    /// The joint (0-based) the error is about, if one.
    pub fn joint(&self) -> Option<usize> {
        match self {
            MjcfError::Model(ModelError::InvalidParameter { joint, .. }) => Some(*joint),
            MjcfError::Unrepresentable { joint, .. } => *joint,
            MjcfError::DuplicateName { second, .. } => Some(*second),
            _ => None,
        }
    }
}

/// How [`to_mjcf_with`] writes the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MjcfOptions {
    /// Raise the smallest principal moment of a link whose inertia breaks the triangle
    /// inequality and has no equivalent MJCF body (see the module docs), instead of refusing
    /// the arm. Off by default: it changes the arm's dynamics.
    pub repair_inertia: bool,
    /// MuJoCo's `timestep`, s (finite, positive): the period of one `mj_step`.
    pub timestep: f64,
}

impl Default for MjcfOptions {
    /// No repair; a 1 ms timestep (armctl's default control period).
    fn default() -> Self {
        Self {
            repair_inertia: false,
            timestep: 1e-3,
        }
    }
}

/// `arm` as an MJCF document (see the [module docs](self) for what goes where), with the load
/// `payload` at the flange (mass kg, centre of mass m and inertia about it kg·m², in the flange
/// frame); `None` writes the arm's own payload ([`ArmModel::payload`]), if it has one, so that
/// the MJCF has the dynamics of the arm as it is. A `payload` given replaces the arm's own, as
/// [`ArmModel::set_payload`] does. Lengths in m, angles in rad, masses in kg, inertias in kg·m²,
/// torques in N·m, gravity in m/s², the timestep 1 ms.
///
/// Refused with [`MjcfError`]: a payload that is not physical, joint names that repeat, a
/// link inertia with no MJCF equivalent (see [`to_mjcf_with`] to repair it).
///
/// ```
/// use armctl::arm::{mjcf, ArmModel, Payload};
///
/// let load = Payload::from_components(2.0, [0.0; 3], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0]);
/// let xml = mjcf::to_mjcf(&ArmModel::vicarm(), Some(&load))?;
/// assert!(xml.starts_with("<mujoco model=\"vicarm\">"));
/// assert!(xml.contains("<body name=\"payload\""));
/// # Ok::<(), mjcf::MjcfError>(())
/// ```
pub fn to_mjcf(arm: &ArmModel, payload: Option<&Payload>) -> Result<String, MjcfError> {
    to_mjcf_with(arm, payload, &MjcfOptions::default())
}

/// How a body moves, as far as the parts of its inertia the joint-space dynamics see go.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// Only translates (every joint up to it prismatic): no rotational inertia is seen.
    Translation,
    /// Turns about one fixed direction only (`dir`, in the body's frame): only the moment about
    /// it is seen. `on_line`: it also never translates except by turning about one line through
    /// its origin, so mass on that line is not seen either.
    OneDirection { dir: Vector3<f64>, on_line: bool },
    /// Anything else.
    General,
}

/// The motion class of every link, from the joint axes at q = 0.
fn motions(arm: &ArmModel) -> Vec<Motion> {
    let n = arm.dof();
    let mut poses = [Isometry3::identity(); MAX_DOF];
    let axis0 = JointAxis {
        kind: JointKind::Revolute,
        direction: Vector3::z(),
        origin: Vector3::zeros(),
    };
    let mut axes = [axis0; MAX_DOF];
    link_poses_and_axes(arm, &vec![0.0; n], &mut poses, &mut axes)
        .expect("zeros are finite and of the arm's length");
    let mut out = Vec::with_capacity(n);
    let mut turn: Option<JointAxis> = None;
    let (mut prismatic, mut general, mut one_line) = (false, false, true);
    for k in 0..n {
        let a = axes[k];
        match a.kind {
            JointKind::Prismatic => prismatic = true,
            JointKind::Revolute => match &turn {
                None => turn = Some(a),
                Some(first) => {
                    let scale = 1.0 + first.origin.norm() + a.origin.norm();
                    if first.direction.cross(&a.direction).norm() > 1e-12 {
                        general = true;
                    } else if (a.origin - first.origin).cross(&first.direction).norm()
                        > 1e-12 * scale
                    {
                        one_line = false;
                    }
                }
            },
        }
        out.push(match (general, &turn) {
            (true, _) => Motion::General,
            (false, None) => Motion::Translation,
            (false, Some(t)) => {
                let dir = poses[k].rotation.inverse() * t.direction;
                Motion::OneDirection {
                    dir,
                    on_line: one_line && !prismatic,
                }
            }
        });
    }
    out
}

/// Principal moments (ascending) and axes (columns of a proper rotation) of a symmetric 3×3
/// inertia. A diagonal one is taken as it is, unsorted, with the identity.
fn principal(i: &Matrix3<f64>) -> ([f64; 3], Rotation3<f64>) {
    if i[(0, 1)] == 0.0
        && i[(0, 2)] == 0.0
        && i[(1, 2)] == 0.0
        && i[(1, 0)] == 0.0
        && i[(2, 0)] == 0.0
        && i[(2, 1)] == 0.0
    {
        return ([i[(0, 0)], i[(1, 1)], i[(2, 2)]], Rotation3::identity());
    }
    let e = i.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
    let mut r = Matrix3::from_columns(&[
        e.eigenvectors.column(order[0]),
        e.eigenvectors.column(order[1]),
        e.eigenvectors.column(order[2]),
    ]);
    if r.determinant() < 0.0 {
        r.set_column(2, &(-r.column(2)));
    }
    (
        order.map(|k| e.eigenvalues[k]),
        Rotation3::from_matrix_unchecked(r),
    )
}

/// How far the largest moment exceeds the sum of the other two (≤ 0 when the triangle
/// inequality holds).
fn deficit(m: &[f64; 3]) -> f64 {
    let mut s = *m;
    s.sort_by(f64::total_cmp);
    s[2] - s[0] - s[1]
}

/// Every moment at least `floor`, and `A + B ≥ C` exactly in floating point (as MuJoCo checks
/// it), by raising the smallest moment; returns how much was added in all.
fn settle(m: &mut [f64; 3], floor: f64) -> f64 {
    let before: f64 = m.iter().sum();
    for v in m.iter_mut() {
        if *v < floor {
            *v = floor;
        }
    }
    let small = (0..3)
        .min_by(|&a, &b| m[a].total_cmp(&m[b]))
        .expect("three");
    let d = deficit(m);
    if d > 0.0 {
        m[small] += d;
    }
    let mut guard = 0;
    while deficit(m) > 0.0 && guard < 64 {
        m[small] = next_up(m[small]);
        guard += 1;
    }
    m.iter().sum::<f64>() - before
}

/// The next larger double (for positive finite values).
fn next_up(x: f64) -> f64 {
    if x <= 0.0 {
        f64::MIN_POSITIVE
    } else {
        f64::from_bits(x.to_bits() + 1)
    }
}

/// A body as MJCF will hold it: mass (kg), centre of mass (m), principal moments (kg·m²) and
/// their axes, in the body's frame; and what was changed, for the comment.
struct MjBody {
    mass: f64,
    com: Vector3<f64>,
    moments: [f64; 3],
    axes: Rotation3<f64>,
    notes: Vec<String>,
}

/// `b` as MuJoCo will take it, for a body of motion `motion`; `moving` applies MuJoCo's floors
/// (a welded body needs none).
fn mujoco_body(
    b: &Inertia,
    motion: Motion,
    moving: bool,
    repair: bool,
    joint: Option<usize>,
    name: &str,
) -> Result<MjBody, MjcfError> {
    let mut notes = Vec::new();
    let mut b = *b;
    if moving && b.mass < MIN_MASS {
        let add = Inertia {
            mass: MIN_MASS - b.mass,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        };
        let exact = matches!(motion, Motion::OneDirection { on_line: true, .. });
        notes.push(format!(
            "mass {} kg raised to {} kg by a point mass at the joint's origin{}",
            num(b.mass),
            num(MIN_MASS),
            if exact {
                ", on the only line the link turns about: the dynamics are unchanged"
            } else {
                ""
            }
        ));
        b = b.combined(&add);
    }
    let floor = if moving { MIN_INERTIA } else { 0.0 };
    let (mut moments, mut axes) = principal(&b.inertia);
    let acceptable = |m: &[f64; 3]| m.iter().all(|v| *v >= floor) && deficit(m) <= 0.0;
    if !acceptable(&moments) {
        let original = moments;
        match motion {
            Motion::Translation => {
                // Rotational inertia is not seen: add the same amount about every axis.
                let add = (floor - original.iter().cloned().fold(f64::INFINITY, f64::min))
                    .max(deficit(&original))
                    .max(0.0);
                for v in &mut moments {
                    *v += add;
                }
                settle(&mut moments, floor);
                notes.push(format!(
                    "principal moments {} kg·m² raised to {} kg·m²: the link only translates, so its rotational inertia is not seen",
                    triple(&original),
                    triple(&moments)
                ));
            }
            Motion::OneDirection { dir, .. } => {
                let alpha = dir.dot(&(b.inertia * dir));
                let value = alpha.max(floor);
                moments = [value; 3];
                axes = Rotation3::identity();
                settle(&mut moments, floor);
                let exact = if value == alpha {
                    "the link turns about one direction only, so only that moment is seen: the dynamics are unchanged".to_string()
                } else {
                    format!("the link turns about one direction only, about which its moment {} kg·m² was raised to {} kg·m²", num(alpha), num(value))
                };
                notes.push(format!("inertia with principal moments {} kg·m² replaced by {} kg·m² about every axis: {exact}", triple(&original), num(value)));
            }
            Motion::General => {
                let largest = original.iter().cloned().fold(0.0, f64::max);
                let d = deficit(&original);
                if d > ROUNDING * largest && !repair {
                    return Err(MjcfError::Unrepresentable {
                        joint,
                        name: name.to_string(),
                        moments: original,
                        deficit: d,
                    });
                }
                let added = settle(&mut moments, floor);
                let why = if d > ROUNDING * largest {
                    "repaired (repair_inertia): the smallest raised until A + B ≥ C, which changes the arm's dynamics"
                } else {
                    "MuJoCo's floor and triangle inequality met, a change of that order"
                };
                notes.push(format!(
                    "principal moments {} kg·m² set to {} kg·m² (+{} kg·m² in all): {why}",
                    triple(&original),
                    triple(&moments),
                    num(added)
                ));
            }
        }
    }
    Ok(MjBody {
        mass: b.mass,
        com: b.com,
        moments,
        axes,
        notes,
    })
}

/// A number as MJCF text: the shortest decimal that reads back to the same double.
fn num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-4..1e7).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

fn triple(m: &[f64; 3]) -> String {
    format!("({}, {}, {})", num(m[0]), num(m[1]), num(m[2]))
}

fn quat(q: &UnitQuaternion<f64>) -> String {
    format!("{} {} {} {}", num(q.w), num(q.i), num(q.j), num(q.k))
}

/// `pos` and `quat` attributes of a transform (the quaternion left out when it is the identity).
fn pose_attrs(p: &Isometry3<f64>) -> String {
    let mut s = format!(" pos=\"{}\"", vec3(&p.translation.vector));
    if p.rotation != UnitQuaternion::identity() {
        let _ = write!(s, " quat=\"{}\"", quat(&p.rotation));
    }
    s
}

/// Text escaped for an XML attribute value (in double quotes).
pub(super) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// Text for an XML comment, which may hold anything but `--` (and may not end in `-`).
fn comment(s: &str) -> String {
    let mut out = s.replace("--", "- -");
    while out.contains("--") {
        out = out.replace("--", "- -");
    }
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

fn inertial(b: &MjBody, indent: &str) -> String {
    let mut s = format!("{indent}<inertial pos=\"{}\"", vec3(&b.com));
    let q = UnitQuaternion::from_rotation_matrix(&b.axes);
    if q != UnitQuaternion::identity() {
        let _ = write!(s, " quat=\"{}\"", quat(&q));
    }
    let _ = writeln!(
        s,
        " mass=\"{}\" diaginertia=\"{} {} {}\"/>",
        num(b.mass),
        num(b.moments[0]),
        num(b.moments[1]),
        num(b.moments[2])
    );
    s
}

/// A visual capsule from the body origin to `to` (m, body frame), or a small sphere when `to` is
/// (nearly) the origin; no contacts and, as the compiler takes inertia from `<inertial>` only,
/// no mass.
fn visual(to: &Vector3<f64>, indent: &str) -> String {
    if to.norm() > 1e-6 {
        format!("{indent}<geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"0.015\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n", vec3(to))
    } else {
        format!("{indent}<geom type=\"sphere\" size=\"0.02\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n")
    }
}

/// As [`to_mjcf`], with `options` (a refusal of an option's value is
/// [`MjcfError::InvalidOption`]).
pub fn to_mjcf_with(
    arm: &ArmModel,
    payload: Option<&Payload>,
    options: &MjcfOptions,
) -> Result<String, MjcfError> {
    if !(options.timestep.is_finite() && options.timestep > 0.0) {
        return Err(MjcfError::InvalidOption {
            quantity: "timestep",
            value: options.timestep,
            reason: "must be finite and positive (s)",
        });
    }
    let load = match payload {
        Some(p) => {
            // the arm's own check of a payload, on a copy
            arm.clone().set_payload(*p)?;
            *p
        }
        None => *arm.payload(),
    };
    let joints = arm.joints();
    for (i, a) in joints.iter().enumerate() {
        if let Some(j) = joints[..i].iter().position(|b| b.name == a.name) {
            return Err(MjcfError::DuplicateName {
                first: j,
                second: i,
                name: a.name.clone(),
            });
        }
    }
    let n = arm.dof();
    let motion = motions(arm);
    let mut bodies = Vec::with_capacity(n);
    for (i, j) in joints.iter().enumerate() {
        bodies.push(mujoco_body(
            &j.link,
            motion[i],
            true,
            options.repair_inertia,
            Some(i),
            &j.name,
        )?);
    }
    let has_load = load.mass != 0.0 || load.inertia != Matrix3::zeros();
    // the payload moves with the last link; its inertia is in the flange frame
    let load_motion = match motion[n - 1] {
        Motion::OneDirection { dir, on_line } => Motion::OneDirection {
            dir: arm.flange().rotation.inverse() * dir,
            on_line,
        },
        m => m,
    };
    let load_body = if has_load {
        Some(mujoco_body(
            &load,
            load_motion,
            false,
            options.repair_inertia,
            None,
            "payload",
        )?)
    } else {
        None
    };

    let mut x = String::new();
    let _ = writeln!(x, "<mujoco model=\"{}\">", escape(&arm.name));
    let _ = writeln!(
        x,
        "  <!-- Written by armctl {} (armctl::arm::mjcf::to_mjcf) from the arm model \"{}\". SI units: m, rad, kg, kg·m², N·m, s.",
        env!("CARGO_PKG_VERSION"),
        comment(&arm.name)
    );
    let _ = writeln!(x, "       damping = B·G² (N·m·s/rad), armature = J_m·G² (kg·m²), frictionloss = mean Coulomb level at the joint (N·m),");
    let _ = writeln!(x, "       motor ctrlrange and forcerange = ± the stall torque K_t·I_max·G (N·m). Not in MuJoCo: backlash, breakaway friction,");
    let _ = writeln!(
        x,
        "       back-EMF, brakes, sensor quantisation and noise. -->"
    );
    for (i, b) in bodies.iter().enumerate() {
        for note in &b.notes {
            let _ = writeln!(
                x,
                "  <!-- link{} ({}): {} -->",
                i + 1,
                comment(&joints[i].name),
                comment(note)
            );
        }
    }
    if let Some(b) = &load_body {
        for note in &b.notes {
            let _ = writeln!(x, "  <!-- payload: {} -->", comment(note));
        }
    }
    let _ = writeln!(
        x,
        "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"false\"/>"
    );
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" gravity=\"{}\" integrator=\"Euler\"/>",
        num(options.timestep),
        vec3(&arm.gravity())
    );
    let _ = writeln!(x, "  <worldbody>");
    for (i, j) in joints.iter().enumerate() {
        let ind = "  ".repeat(i + 2);
        let inner = "  ".repeat(i + 3);
        let _ = writeln!(
            x,
            "{ind}<body name=\"link{}\"{}>",
            i + 1,
            pose_attrs(&j.placement)
        );
        let d = &j.drive;
        let kind = match j.kind {
            JointKind::Revolute => "hinge",
            JointKind::Prismatic => "slide",
        };
        let range = if j.min_position.is_finite() && j.max_position.is_finite() {
            format!(
                "limited=\"true\" range=\"{} {}\"",
                num(j.min_position),
                num(j.max_position)
            )
        } else {
            "limited=\"false\"".to_string()
        };
        let friction = 0.5 * (d.coulomb_link(true) + d.coulomb_link(false));
        let _ = writeln!(
            x,
            "{inner}<joint name=\"{}\" type=\"{kind}\" axis=\"{}\" {range} damping=\"{}\" armature=\"{}\" frictionloss=\"{}\"/>",
            escape(&j.name),
            vec3(&j.axis.into_inner()),
            num(d.viscous_link()),
            num(d.armature()),
            num(friction)
        );
        x.push_str(&inertial(&bodies[i], &inner));
        let next = if i + 1 < n {
            joints[i + 1].placement.translation.vector
        } else {
            arm.flange().translation.vector
        };
        x.push_str(&visual(&next, &inner));
    }
    let last = "  ".repeat(n + 2);
    let _ = writeln!(
        x,
        "{last}<site name=\"flange\"{}/>",
        pose_attrs(arm.flange())
    );
    if let Some(b) = &load_body {
        let _ = writeln!(
            x,
            "{last}<body name=\"payload\"{}>",
            pose_attrs(arm.flange())
        );
        x.push_str(&inertial(b, &format!("{last}  ")));
        let _ = writeln!(x, "{last}  <geom type=\"sphere\" pos=\"{}\" size=\"0.03\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>", vec3(&load.com));
        let _ = writeln!(x, "{last}</body>");
    }
    for i in (0..n).rev() {
        let _ = writeln!(x, "{}</body>", "  ".repeat(i + 2));
    }
    let _ = writeln!(x, "  </worldbody>");
    let _ = writeln!(x, "  <actuator>");
    for j in joints {
        let stall = j.drive.max_torque();
        let limits = if stall.is_finite() {
            format!(" ctrllimited=\"true\" ctrlrange=\"{} {}\" forcelimited=\"true\" forcerange=\"{} {}\"", num(-stall), num(stall), num(-stall), num(stall))
        } else {
            " ctrllimited=\"false\" forcelimited=\"false\"".to_string()
        };
        let _ = writeln!(
            x,
            "    <motor name=\"{}\" joint=\"{}\" gear=\"1\"{limits}/>",
            escape(&j.name),
            escape(&j.name)
        );
    }
    let _ = writeln!(x, "  </actuator>");
    let _ = writeln!(x, "</mujoco>");
    Ok(x)
}

#[cfg(test)]
mod tests;
