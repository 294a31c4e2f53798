//! The composite-rigid-body algorithm (Walker & Orin 1982; spatial form after Featherstone
//! 2008, table 6.2): the joint-space mass matrix.
//!
//! Each link's inertia is accumulated inward into the inertia of the whole subtree it carries;
//! column `i` of the mass matrix is the force that subtree needs to accelerate along joint `i`,
//! carried inward and projected on each joint it passes.

use super::spatial::{Chain, RigidInertia};
use crate::MAX_DOF;

/// The mass matrix (kg·m², kg·m or kg by joint kinds), written row-major with row stride
/// `stride` into `m`, full and symmetric.
#[inline]
pub(crate) fn crba(chain: &Chain, m: &mut [f64], stride: usize) {
    let n = chain.n;
    let mut composite: [RigidInertia; MAX_DOF] = chain.body;
    for i in (1..n).rev() {
        let inner = chain.x[i].inertia_to_parent(&composite[i]);
        composite[i - 1] = composite[i - 1].add(&inner);
    }
    for i in 0..n {
        let mut f = composite[i].apply(&chain.s[i]);
        m[i * stride + i] = chain.s[i].dot(&f);
        let mut j = i;
        while j > 0 {
            f = chain.x[j].force_to_parent(&f);
            j -= 1;
            let mij = chain.s[j].dot(&f);
            m[i * stride + j] = mij;
            m[j * stride + i] = mij;
        }
    }
}
