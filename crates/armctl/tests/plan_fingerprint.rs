//! Every output bit of the planner over a fixed problem set (Ruckig's distribution pushed
//! towards the edges: starts above the limit, zero displacements, zero final velocities,
//! bounded ranges; 1, 3, 6 and 7 joints; both policies, both shapes, illogical calls refused or
//! planned, the no-overspeeding band on and off), hashed and compared with the value stored
//! here. A change meant only to make the planner faster must leave it unchanged; a change of
//! behaviour changes it, and the commit that makes it stores the new value and says why.
//!
//! `cargo run --release -p armctl --example plan_count -- 0 fingerprint 1024` prints the same
//! values from a release build (they must agree: no fast-math, no fused multiply-add).

use armctl_support::plan_fingerprint;

/// The stored fingerprints for 1, 3, 6 and 7 joints, 1024 problems each.
const STORED: [u64; 4] = [
    0xc4e13ed68903f211,
    0xb44c8aaf354abd31,
    0x3dd4a669b65aa421,
    0xa8d105989a47cfdb,
];

#[test]
fn every_output_bit_is_unchanged() {
    let now = plan_fingerprint::fingerprints(1024);
    assert_eq!(now, STORED, "the planner's output changed: {now:#018x?}");
}
