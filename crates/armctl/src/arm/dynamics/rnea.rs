//! The recursive Newton–Euler algorithm (Luh, Walker & Paul 1980; in spatial form after
//! Featherstone 2008, table 5.1): joint efforts from positions, velocities and accelerations.
//!
//! Velocities and accelerations run outward from the base, each link's net force is found in
//! its own frame, and the forces are carried back inward; gravity enters as an upward
//! acceleration of the base. Everything is expressed in the links' own frames.

use super::spatial::{Chain, Force, Motion};
use crate::MAX_DOF;
use nalgebra::{Matrix3, Vector3};

/// What the recursion includes besides the chain itself.
pub(crate) struct Terms<'a> {
    /// Joint velocities, rad/s or m/s (`None`: at rest).
    pub qd: Option<&'a [f64]>,
    /// Joint accelerations, rad/s² or m/s² (`None`: zero).
    pub qdd: Option<&'a [f64]>,
    /// Gravity in the base frame, m/s² (`None`: no gravity).
    pub gravity: Option<Vector3<f64>>,
    /// Wrenches applied to the links, `[fx, fy, fz, nx, ny, nz]` in base axes, moment about
    /// the link origin (`None`: none).
    pub external: Option<&'a [[f64; 6]]>,
}

/// Joint efforts for `terms`, written into `tau[..chain.n]`.
#[inline]
pub(crate) fn rnea(chain: &Chain, terms: &Terms<'_>, tau: &mut [f64]) {
    let n = chain.n;
    let mut f = [Force::ZERO; MAX_DOF];
    let mut v_parent = Motion::ZERO;
    let mut a_parent = Motion {
        ang: Vector3::zeros(),
        lin: -terms.gravity.unwrap_or_else(Vector3::zeros),
    };
    // Orientation of each link in the base, needed only to bring external wrenches in.
    let mut r_world = Matrix3::identity();
    for i in 0..n {
        let x = &chain.x[i];
        let s = &chain.s[i];
        let body = &chain.body[i];
        let mut a = x.motion_to_child(&a_parent);
        if let Some(qdd) = terms.qdd {
            a = a.add(&s.scaled(qdd[i]));
        }
        let fi = if let Some(qd) = terms.qd {
            let sqd = s.scaled(qd[i]);
            let v = x.motion_to_child(&v_parent).add(&sqd);
            a = a.add(&v.cross_motion(&sqd));
            let fi = body.apply(&a).add(&v.cross_force(&body.apply(&v)));
            v_parent = v;
            fi
        } else {
            body.apply(&a)
        };
        f[i] = fi;
        if let Some(ext) = terms.external {
            r_world *= x.rot;
            let w = &ext[i];
            let force = r_world.tr_mul(&Vector3::new(w[0], w[1], w[2]));
            let moment = r_world.tr_mul(&Vector3::new(w[3], w[4], w[5]));
            f[i] = f[i].sub(&Force {
                ang: moment,
                lin: force,
            });
        }
        a_parent = a;
    }
    for i in (0..n).rev() {
        tau[i] = chain.s[i].dot(&f[i]);
        if i > 0 {
            let fp = chain.x[i].force_to_parent(&f[i]);
            f[i - 1] = f[i - 1].add(&fp);
        }
    }
}
