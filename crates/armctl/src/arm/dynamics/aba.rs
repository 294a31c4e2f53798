//! The articulated-body algorithm (Featherstone 1983; 2008, table 7.1): joint accelerations
//! from efforts in time linear in the number of joints.
//!
//! An outward pass finds velocities and velocity-product accelerations; an inward pass folds
//! each link and everything beyond it into an articulated-body inertia and bias force seen
//! through its joint; an outward pass then solves for each joint's acceleration in turn.

use super::spatial::{ArticulatedInertia, Chain, Force, Motion};
use super::DynamicsError;
use crate::MAX_DOF;
use nalgebra::Vector3;

/// Joint accelerations into `qdd[..n]` for efforts `tau`, with `armature` (kg·m²) added to
/// each joint's own inertia when given. `Singular` when a joint's articulated inertia is not
/// positive.
#[inline]
pub(crate) fn aba(
    chain: &Chain,
    qd: &[f64],
    tau: &[f64],
    armature: Option<&[f64]>,
    gravity: Vector3<f64>,
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = chain.n;
    let mut c = [Motion::ZERO; MAX_DOF];
    let mut ia = [ArticulatedInertia::from_rigid(&chain.body[0]); MAX_DOF];
    let mut pa = [Force::ZERO; MAX_DOF];
    let mut v_parent = Motion::ZERO;
    for i in 0..n {
        let sqd = chain.s[i].scaled(qd[i]);
        let v = chain.x[i].motion_to_child(&v_parent).add(&sqd);
        c[i] = v.cross_motion(&sqd);
        let body = &chain.body[i];
        ia[i] = ArticulatedInertia::from_rigid(body);
        pa[i] = v.cross_force(&body.apply(&v));
        v_parent = v;
    }
    let mut u_vec = [Force::ZERO; MAX_DOF];
    let mut d_inv = [0.0; MAX_DOF];
    let mut u = [0.0; MAX_DOF];
    for i in (0..n).rev() {
        let s = &chain.s[i];
        let ui = ia[i].apply(s);
        let d = s.dot(&ui) + armature.map_or(0.0, |a| a[i]);
        // A joint carrying nothing (zero inertia through it) cannot be accelerated by a finite
        // effort: refuse rather than divide.
        let scale = 1e-12 * (1.0 + ia[i].a.abs().max() + ia[i].c.abs().max());
        // Written so that a NaN pivot is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > scale) {
            return Err(DynamicsError::Singular { joint: i });
        }
        let di = 1.0 / d;
        u_vec[i] = ui;
        d_inv[i] = di;
        u[i] = tau[i] - s.dot(&pa[i]);
        if i > 0 {
            let mut art = ia[i];
            art.a -= (ui.ang * ui.ang.transpose()) * di;
            art.b -= (ui.ang * ui.lin.transpose()) * di;
            art.c -= (ui.lin * ui.lin.transpose()) * di;
            let bias = pa[i].add(&art.apply(&c[i])).add(&ui.scaled(u[i] * di));
            let x = &chain.x[i];
            let art_parent = x.articulated_to_parent(&art);
            ia[i - 1].add_assign(&art_parent);
            pa[i - 1] = pa[i - 1].add(&x.force_to_parent(&bias));
        }
    }
    let mut a_parent = Motion {
        ang: Vector3::zeros(),
        lin: -gravity,
    };
    for i in 0..n {
        let a = chain.x[i].motion_to_child(&a_parent).add(&c[i]);
        let ui = &u_vec[i];
        let qddi = (u[i] - (ui.ang.dot(&a.ang) + ui.lin.dot(&a.lin))) * d_inv[i];
        qdd[i] = qddi;
        a_parent = a.add(&chain.s[i].scaled(qddi));
    }
    Ok(())
}
