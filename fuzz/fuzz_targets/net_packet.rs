//! Arbitrary bytes into the link's two packet parsers, and valid packets built from them with
//! bits flipped: no panic, an accepted packet is exactly its encoding, a refusal names what
//! the bytes hold, flipped bits are refused. Shared with the seeded run in the suite
//! (`crates/armctl/tests/net_fuzz.rs`).
#![no_main]

use armctl_support::net_fuzz_case as fuzz_case;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_case::net_packet_case(bytes);
});
