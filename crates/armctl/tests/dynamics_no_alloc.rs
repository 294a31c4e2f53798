//! The dynamics functions run in a 1 kHz control loop: they must not touch the heap. The
//! counting allocator of `support/` wraps the system one for this test binary and this
//! thread's count must not move.

use armctl::arm::dynamics::*;
use armctl::arm::{ArmModel, Inertia};

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

#[test]
fn no_function_allocates() {
    let mut model = ArmModel::puma560();
    model
        .set_payload(Inertia::from_components(
            1.0,
            [0.0, 0.0, 0.05],
            [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let q = [0.1, 0.7, -2.0, 0.3, 0.5, -0.4];
    let qd = [0.5, -0.2, 0.3, 1.0, -1.5, 2.0];
    let qdd = [1.0, 2.0, -1.0, 0.5, 0.0, 3.0];
    let ext = [[1.0, 2.0, 3.0, 0.1, 0.2, 0.3]; 6];
    let armature = [0.78, 2.3, 0.58, 0.19, 0.17, 0.19];
    let mut tau = [0.0; 6];
    let mut m = [0.0; 36];
    let mut out = [0.0; 6];
    let before = allocations();
    for _ in 0..10 {
        inverse_dynamics(&model, &q, &qd, &qdd, &mut tau).unwrap();
        inverse_dynamics_with_external_forces(&model, &q, &qd, &qdd, &ext, &mut tau).unwrap();
        mass_matrix(&model, &q, &mut m).unwrap();
        gravity(&model, &q, &mut tau).unwrap();
        coriolis(&model, &q, &qd, &mut tau).unwrap();
        forward_dynamics(&model, &q, &qd, &tau, &mut out).unwrap();
        forward_dynamics_aba(&model, &q, &qd, &tau, &mut out).unwrap();
        forward_dynamics_cholesky(&model, &q, &qd, &tau, &mut out).unwrap();
        forward_dynamics_with_armature(&model, &q, &qd, &tau, &armature, &mut out).unwrap();
        forward_dynamics_aba_with_armature(&model, &q, &qd, &tau, &armature, &mut out).unwrap();
        // Error paths too.
        let _ = inverse_dynamics(&model, &q[..3], &qd, &qdd, &mut tau);
        let _ = gravity(&model, &[f64::NAN; 6], &mut tau);
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "dynamics allocated {} times",
        after - before
    );
}
