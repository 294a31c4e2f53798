//! The link's packet parsers fuzzed, seeded: the same case as the cargo-fuzz target
//! `net_packet` (`crates/armctl-support/src/net_fuzz_case.rs`), on 5 000 inputs here;
//! `ARMCTL_NET_FUZZ_INPUTS=10000000 cargo test --release -p armctl --test net_fuzz` runs ten
//! million.

use armctl_support::fuzz_input;
use armctl_support::net_fuzz_case as fuzz_case;

use armctl::net::packet::state_size;
use armctl::net::{StatePacket, TorquePacket};
use armctl::signals::JointVector;

fn inputs() -> u64 {
    std::env::var("ARMCTL_NET_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5_000)
}

/// Catches a parser that panics on some bytes, accepts a packet it does not reproduce,
/// names a reason the bytes do not show, or lets a few flipped bits through.
#[test]
fn packet_inputs() {
    let n = inputs();
    let began = std::time::Instant::now();
    fuzz_input::drive("net_packet", 21, n, 240, fuzz_case::net_packet_case);
    eprintln!("{n} inputs in {:.1} s", began.elapsed().as_secs_f64());
}

/// Valid packets as inputs (random bytes seldom make one): each with its first byte choosing
/// the joint count the parsers expect, the right one and others.
#[test]
fn valid_packets_as_inputs() {
    for n in 1..=armctl::MAX_DOF {
        let p = JointVector::from_slice(&vec![0.5; n]).unwrap();
        let s = StatePacket {
            sequence: 3,
            time: 1.0,
            position: p,
            velocity: p,
            brakes: 1,
        };
        let mut b = vec![0u8; 1 + state_size(n)];
        s.encode(&mut b[1..]).unwrap();
        for dof in 0..14u8 {
            b[0] = dof << 4;
            fuzz_case::net_packet_case(&b);
        }
        let t = TorquePacket {
            sequence: 3,
            answers: 2,
            torque: p,
        };
        let mut b = vec![0u8; 1 + armctl::net::packet::torque_size(n)];
        t.encode(&mut b[1..]).unwrap();
        b[0] = (n as u8) << 4;
        fuzz_case::net_packet_case(&b);
    }
}
