//! The counter itself, installed as this test binary's allocator.

use armctl_support::counting_alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_counter_sees_allocations_and_reallocations() {
    let before = allocations();
    let mut v = std::hint::black_box(Vec::<u8>::with_capacity(16));
    assert_eq!(allocations() - before, 1, "an allocation");
    v.extend_from_slice(&[1u8; 64]);
    assert_eq!(allocations() - before, 2, "a reallocation");
    let z = std::hint::black_box(vec![0u64; 32]);
    assert_eq!(allocations() - before, 3, "a zeroed allocation");
    drop((v, z));
    assert_eq!(allocations() - before, 3, "freeing is not counted");
}
