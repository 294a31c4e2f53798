//! Spatial algebra in 3-D form: motion and force vectors as pairs of 3-vectors, rigid
//! transforms as a rotation matrix and a translation, inertias as their 3×3 blocks. Working in
//! this form, rather than with 6×6 matrices, skips the many structural zeros.
//!
//! Conventions: a motion vector is `(ω, v)` with `v` the velocity of the body point at the
//! frame's origin; a force vector is `(n, f)` with `n` the moment about the frame's origin. A
//! [`Xform`] maps child-frame coordinates into the parent frame: `x_parent = rot · x_child + pos`.

use crate::arm::model::{ArmModel, Inertia, Joint, JointKind};
use crate::MAX_DOF;
use nalgebra::{Isometry3, Matrix3, Vector3};

/// A spatial motion vector: angular part in rad/s (rad/s²), linear part in m/s (m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

/// A spatial force vector: moment about the origin in N·m, force in N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Force {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    #[inline(always)]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    /// `self ×ₘ m`: the derivative of motion `m` in a frame moving with `self`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// `self ×* f`: the derivative of force `f` in a frame moving with `self`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// The power pairing `self · f`.
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }
}

impl Force {
    pub const ZERO: Force = Force {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn add(&self, o: &Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    #[inline(always)]
    pub fn sub(&self, o: &Force) -> Force {
        Force {
            ang: self.ang - o.ang,
            lin: self.lin - o.lin,
        }
    }

    #[inline(always)]
    pub fn scaled(&self, s: f64) -> Force {
        Force {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }
}

/// The skew matrix `[p]×` with `[p]× x = p × x`.
#[inline(always)]
pub(crate) fn skew(p: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -p.z, p.y, p.z, 0.0, -p.x, -p.y, p.x, 0.0)
}

/// Mass properties of a rigid body about its frame's origin: mass (kg), first moment of mass
/// `h = m·c` (kg·m) and rotational inertia about the origin (kg·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidInertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub rot: Matrix3<f64>,
}

impl RigidInertia {
    pub const ZERO: RigidInertia = RigidInertia {
        mass: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        rot: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass, centre of mass and inertia about the centre of mass.
    #[inline]
    pub fn from_inertia(b: &Inertia) -> Self {
        let c = b.com;
        let m = b.mass;
        // I_origin = I_com + m (|c|² 1 − c cᵀ)
        let rot = b.inertia + (Matrix3::from_diagonal_element(c.dot(&c)) - c * c.transpose()) * m;
        Self {
            mass: m,
            h: c * m,
            rot,
        }
    }

    #[inline(always)]
    pub fn add(&self, o: &RigidInertia) -> RigidInertia {
        RigidInertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            rot: self.rot + o.rot,
        }
    }

    /// The momentum `I·v` of the body moving with `v`.
    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            ang: self.rot * v.ang + self.h.cross(&v.lin),
            lin: v.lin * self.mass - self.h.cross(&v.ang),
        }
    }
}

/// An articulated-body inertia, `[[a, b], [bᵀ, c]]` acting on `(ω, v)`: `a` and `c` symmetric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArticulatedInertia {
    pub a: Matrix3<f64>,
    pub b: Matrix3<f64>,
    pub c: Matrix3<f64>,
}

impl ArticulatedInertia {
    #[inline(always)]
    pub fn from_rigid(r: &RigidInertia) -> Self {
        Self {
            a: r.rot,
            b: skew(&r.h),
            c: Matrix3::from_diagonal_element(r.mass),
        }
    }

    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            ang: self.a * v.ang + self.b * v.lin,
            lin: self.b.tr_mul(&v.ang) + self.c * v.lin,
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &ArticulatedInertia) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// A rigid transform from a child frame into its parent: rotation and the child's origin in
/// the parent (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Xform {
    pub rot: Matrix3<f64>,
    pub pos: Vector3<f64>,
}

impl Xform {
    pub const IDENTITY: Xform = Xform {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Self {
            rot: iso.rotation.to_rotation_matrix().into_inner(),
            pos: iso.translation.vector,
        }
    }

    /// A motion vector of the parent frame, expressed in the child frame.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.rot.tr_mul(&m.ang),
            lin: self.rot.tr_mul(&(m.lin + m.ang.cross(&self.pos))),
        }
    }

    /// A force vector of the child frame, expressed in the parent frame.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.pos.cross(&lin),
            lin,
        }
    }

    /// A rigid inertia of the child frame, expressed in the parent frame.
    #[inline(always)]
    pub fn inertia_to_parent(&self, b: &RigidInertia) -> RigidInertia {
        let p = self.pos;
        let hr = self.rot * b.h;
        let ir = self.rot * b.rot * self.rot.transpose();
        let ph = p.dot(&hr);
        let m = b.mass;
        let rot = ir - (p * p.transpose()) * m - (hr * p.transpose() + p * hr.transpose())
            + Matrix3::from_diagonal_element(m * p.dot(&p) + 2.0 * ph);
        RigidInertia {
            mass: m,
            h: hr + p * m,
            rot,
        }
    }

    /// An articulated inertia of the child frame, expressed in the parent frame.
    #[inline(always)]
    pub fn articulated_to_parent(&self, i: &ArticulatedInertia) -> ArticulatedInertia {
        let r = &self.rot;
        let a = r * i.a * r.transpose();
        let b = r * i.b * r.transpose();
        let c = r * i.c * r.transpose();
        let px = skew(&self.pos);
        let pc = px * c;
        let pbt = px * b.transpose();
        ArticulatedInertia {
            a: a + pbt + pbt.transpose() - pc * px,
            b: b + pc,
            c,
        }
    }
}

/// The arm at one configuration, in the form the algorithms use: each joint's transform from
/// its moving frame to its parent's, its motion subspace in its moving frame, and each link's
/// inertia (the last one with the payload merged in).
pub(crate) struct Chain {
    pub n: usize,
    pub x: [Xform; MAX_DOF],
    pub s: [Motion; MAX_DOF],
    pub body: [RigidInertia; MAX_DOF],
}

/// The parts of a [`Chain`] that do not depend on the joint positions, worked out once for a
/// model (and its payload) by whoever evaluates it at many configurations.
#[derive(Debug, Clone)]
pub(crate) struct ChainConst {
    n: usize,
    place: [Xform; MAX_DOF],
    kind: [JointKind; MAX_DOF],
    axis: [Vector3<f64>; MAX_DOF],
    body: [RigidInertia; MAX_DOF],
}

impl ChainConst {
    /// The position-independent parts of `model`'s chain: each joint's placement, kind and
    /// axis ([`ChainConst::joint`]), and the bodies ([`ChainConst::bodies`]).
    #[inline]
    pub fn new(model: &ArmModel) -> Self {
        let mut c = ChainConst {
            n: model.dof(),
            place: [Xform::IDENTITY; MAX_DOF],
            kind: [JointKind::Revolute; MAX_DOF],
            axis: [Vector3::zeros(); MAX_DOF],
            body: Self::bodies(model),
        };
        for (i, joint) in model.joints().iter().enumerate() {
            (c.place[i], c.kind[i], c.axis[i]) = Self::joint(joint);
        }
        c
    }

    /// One joint's position-independent parts: its placement as a transform, its kind, its
    /// unit axis in its own frame.
    #[inline(always)]
    fn joint(joint: &Joint) -> (Xform, JointKind, Vector3<f64>) {
        (
            Xform::from_isometry(&joint.placement),
            joint.kind,
            joint.axis.into_inner(),
        )
    }

    /// Each link's inertia about its frame's origin, the payload merged into the last link
    /// (entries past the arm's joints zero).
    #[inline(always)]
    fn bodies(model: &ArmModel) -> [RigidInertia; MAX_DOF] {
        let n = model.dof();
        let mut body = [RigidInertia::ZERO; MAX_DOF];
        for (b, joint) in body.iter_mut().zip(model.joints()) {
            *b = RigidInertia::from_inertia(&joint.link);
        }
        if model.payload().mass != 0.0 || model.payload().inertia != Matrix3::zeros() {
            let flange = Xform::from_isometry(model.flange());
            let load = flange.inertia_to_parent(&RigidInertia::from_inertia(model.payload()));
            body[n - 1] = body[n - 1].add(&load);
        }
        body
    }

    /// Whether these are the constants of an arm with `n` joints.
    pub fn dof(&self) -> usize {
        self.n
    }
}

/// Joint `kind` about or along unit `k` at position `q`, placed by `place`: its transform from
/// its moving frame to its parent's, and its motion subspace.
#[inline(always)]
fn joint_xform(place: &Xform, kind: JointKind, k: Vector3<f64>, q: f64) -> (Xform, Motion) {
    match kind {
        JointKind::Revolute => {
            let (sn, cs) = q.sin_cos();
            let rot = if k == Vector3::z() {
                // Rz(q): column 0 → c·P0 + s·P1, column 1 → −s·P0 + c·P1.
                let p0 = place.rot.column(0);
                let p1 = place.rot.column(1);
                Matrix3::from_columns(&[
                    p0 * cs + p1 * sn,
                    p1 * cs - p0 * sn,
                    place.rot.column(2).into_owned(),
                ])
            } else {
                // Rodrigues: c·1 + s·[k]× + (1 − c)·k kᵀ.
                let m = Matrix3::from_diagonal_element(cs)
                    + skew(&k) * sn
                    + (k * k.transpose()) * (1.0 - cs);
                place.rot * m
            };
            (
                Xform {
                    rot,
                    pos: place.pos,
                },
                Motion {
                    ang: k,
                    lin: Vector3::zeros(),
                },
            )
        }
        JointKind::Prismatic => (
            Xform {
                rot: place.rot,
                pos: place.pos + place.rot * (k * q),
            },
            Motion {
                ang: Vector3::zeros(),
                lin: k,
            },
        ),
    }
}

impl Chain {
    /// Build the chain for positions `q` (already checked: `model.dof()` finite entries): the
    /// model's position-independent parts as [`ChainConst`] defines them, placed at `q` as
    /// [`Chain::from_const`] places them (the same numbers, without keeping the constants).
    #[inline]
    pub fn new(model: &ArmModel, q: &[f64]) -> Self {
        let mut chain = Chain {
            n: model.dof(),
            x: [Xform::IDENTITY; MAX_DOF],
            s: [Motion::ZERO; MAX_DOF],
            body: ChainConst::bodies(model),
        };
        for (i, (joint, &qi)) in model.joints().iter().zip(q).enumerate() {
            let (place, kind, axis) = ChainConst::joint(joint);
            (chain.x[i], chain.s[i]) = joint_xform(&place, kind, axis, qi);
        }
        chain
    }

    /// The chain at positions `q` (at least `c.dof()` finite entries) from a model's
    /// position-independent parts `c`: each joint's transform and motion subspace at its
    /// position; the bodies as they are.
    #[inline]
    pub fn from_const(c: &ChainConst, q: &[f64]) -> Self {
        let n = c.n;
        let mut chain = Chain {
            n,
            x: [Xform::IDENTITY; MAX_DOF],
            s: [Motion::ZERO; MAX_DOF],
            body: c.body,
        };
        for (i, &qi) in q[..n].iter().enumerate() {
            (chain.x[i], chain.s[i]) = joint_xform(&c.place[i], c.kind[i], c.axis[i], qi);
        }
        chain
    }
}
