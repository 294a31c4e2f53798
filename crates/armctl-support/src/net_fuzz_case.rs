//! The link's packet parsers under arbitrary bytes, shared by the cargo-fuzz target
//! (`fuzz/fuzz_targets/net_packet.rs`) and the seeded run in the suite (`tests/net_fuzz.rs`):
//! no dependencies beyond armctl.
//!
//! The first byte chooses the joint count the parsers expect (its high nibble, 0 to 13: out
//! of range included) and, its lowest bit set, a second case: a valid packet built from the
//! rest of the bytes (numbers read as raw IEEE bits), then up to four of its bits flipped.
//!
//! Invariants checked (a panic is a finding):
//! * both parsers return, whatever the bytes;
//! * a packet accepted is exactly the encoding of what was parsed (nothing ignored, nothing
//!   read twice), of the expected joint count, every number finite, no stray brake flag;
//! * a refusal is true: the size, magic, version, joint count or checksum it names is what
//!   the bytes hold, and a content refusal (non-finite, brake flags) comes with a valid
//!   checksum;
//! * a packet built from finite numbers encodes and parses back bit for bit; one with a
//!   non-finite number is refused by the encoder;
//! * one to four bits flipped in a valid packet are always refused (CRC-32 detects every
//!   error of up to four bits in packets this short).
#![allow(dead_code)]

use armctl::net::packet::{
    state_size, torque_size, MAX_STATE_SIZE, MAX_TORQUE_SIZE, PREFIX_SIZE, STATE_MAGIC,
    TORQUE_MAGIC,
};
use armctl::net::{checksum, PacketError, StatePacket, TorquePacket, PROTOCOL_VERSION};
use armctl::signals::JointVector;
use armctl::MAX_DOF;

/// Feed `bytes` to both parsers and check the invariants (see the module).
pub fn net_packet_case(bytes: &[u8]) {
    let Some((&mode, rest)) = bytes.split_first() else {
        return;
    };
    let dof = usize::from(mode >> 4) % (MAX_DOF + 2);
    check_state(rest, dof);
    check_torque(rest, dof);
    if mode & 1 == 1 {
        built(rest, 1 + usize::from(mode >> 4) % MAX_DOF);
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

/// What every refusal up to the checksum claims, checked against the bytes.
fn check_refusal(
    bytes: &[u8],
    dof: usize,
    e: PacketError,
    magic: [u8; 4],
    size: fn(usize) -> usize,
) {
    let len = bytes.len();
    match e {
        PacketError::Size { expected, got } => {
            assert_eq!(got, len, "{e}");
            assert!(len < PREFIX_SIZE || expected != len, "{e}");
            if len >= PREFIX_SIZE {
                assert_eq!(expected, size(dof), "{e}");
            }
        }
        PacketError::Magic { expected, got } => {
            assert!(
                expected == magic && got != magic && got[..] == bytes[..4],
                "{e}"
            );
        }
        PacketError::Version { expected, got } => {
            assert!(
                expected == PROTOCOL_VERSION && got != expected && got == u16_at(bytes, 4),
                "{e}"
            );
        }
        PacketError::JointCount { expected, got } => {
            assert!(
                expected == dof && got == usize::from(u16_at(bytes, 6)),
                "{e}"
            );
            assert!(got == 0 || got > MAX_DOF || got != dof, "{e}");
        }
        PacketError::Checksum { got, computed } => {
            assert!(len == size(dof) && got != computed, "{e}");
            assert_eq!(computed, checksum(&bytes[..len - 4]), "{e}");
            assert_eq!(got.to_le_bytes()[..], bytes[len - 4..], "{e}");
        }
        PacketError::NonFinite { .. } | PacketError::BrakeFlags { .. } => {
            // refused on content: the frame itself was whole
            assert!(
                len == size(dof)
                    && checksum(&bytes[..len - 4]).to_le_bytes()[..] == bytes[len - 4..],
                "{e}"
            );
        }
    }
}

fn check_state(bytes: &[u8], dof: usize) {
    match StatePacket::decode(bytes, dof) {
        Ok(p) => {
            assert_eq!(p.dof(), dof);
            assert!(
                p.time.is_finite()
                    && p.position
                        .iter()
                        .chain(p.velocity.iter())
                        .all(|v| v.is_finite())
            );
            assert_eq!(p.brakes >> dof, 0);
            let mut buf = [0u8; MAX_STATE_SIZE];
            let n = p.encode(&mut buf).expect("what was accepted encodes");
            assert_eq!(
                &buf[..n],
                bytes,
                "a state packet accepted is the encoding of what was read"
            );
        }
        Err(e) => {
            if let PacketError::NonFinite { field, joint } = e {
                let at = match field {
                    "time" => 16,
                    "position" => 28 + 8 * joint,
                    "velocity" => 28 + 8 * (dof + joint),
                    other => panic!("a state packet has no field {other}"),
                };
                let v = f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
                assert!(!v.is_finite(), "{e}: {v}");
            }
            if let PacketError::BrakeFlags { got, .. } = e {
                assert!(got >> dof != 0, "{e}");
            }
            check_refusal(bytes, dof, e, STATE_MAGIC, state_size);
        }
    }
}

fn check_torque(bytes: &[u8], dof: usize) {
    match TorquePacket::decode(bytes, dof) {
        Ok(p) => {
            assert_eq!(p.dof(), dof);
            assert!(p.torque.iter().all(|v| v.is_finite()));
            let mut buf = [0u8; MAX_TORQUE_SIZE];
            let n = p.encode(&mut buf).expect("what was accepted encodes");
            assert_eq!(
                &buf[..n],
                bytes,
                "a torque packet accepted is the encoding of what was read"
            );
        }
        Err(e) => {
            if let PacketError::NonFinite { field, joint } = e {
                assert_eq!(field, "torque");
                let at = 24 + 8 * joint;
                let v = f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
                assert!(!v.is_finite(), "{e}: {v}");
            }
            assert!(
                !matches!(e, PacketError::BrakeFlags { .. }),
                "a torque packet has no brake flags"
            );
            check_refusal(bytes, dof, e, TORQUE_MAGIC, torque_size);
        }
    }
}

/// Bytes read in order, zeros past the end.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn u64(&mut self) -> u64 {
        let mut a = [0u8; 8];
        let take = self.0.len().min(8);
        a[..take].copy_from_slice(&self.0[..take]);
        self.0 = &self.0[take..];
        u64::from_le_bytes(a)
    }
    fn f64(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }
}

/// Flip up to four distinct bits of `b`, chosen by `r`; whether any was flipped.
fn flip(b: &mut [u8], r: &mut Reader) -> bool {
    let word = r.u64();
    let count = 1 + (word & 3) as usize;
    let bits = 8 * b.len() as u64;
    let mut chosen = [u64::MAX; 4];
    for k in 0..count {
        let bit = (word >> (2 + 15 * k)) % bits;
        if !chosen.contains(&bit) {
            chosen[k] = bit;
            b[(bit / 8) as usize] ^= 1 << (bit % 8);
        }
    }
    chosen.iter().any(|c| *c != u64::MAX)
}

fn built(rest: &[u8], n: usize) {
    let mut r = Reader(rest);
    let sequence = r.u64();
    let answers = r.u64();
    let time = r.f64();
    let brakes = (r.u64() as u32) & ((1u32 << n) - 1);
    let mut position = JointVector::zeros(n).unwrap();
    let mut velocity = position;
    let mut torque = position;
    for i in 0..n {
        position[i] = r.f64();
        velocity[i] = r.f64();
        torque[i] = r.f64();
    }
    let s = StatePacket {
        sequence,
        time,
        position,
        velocity,
        brakes,
    };
    let mut buf = [0u8; MAX_STATE_SIZE];
    let finite = time.is_finite()
        && position
            .iter()
            .chain(velocity.iter())
            .all(|v| v.is_finite());
    match s.encode(&mut buf) {
        Ok(len) => {
            assert!(finite, "a non-finite state was encoded");
            let back = StatePacket::decode(&buf[..len], n).expect("a valid state packet parses");
            assert!(
                back.sequence == s.sequence
                    && back.brakes == s.brakes
                    && back.time.to_bits() == s.time.to_bits()
            );
            assert!(back
                .position
                .iter()
                .zip(s.position.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            assert!(back
                .velocity
                .iter()
                .zip(s.velocity.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            let b = &mut buf[..len];
            if flip(b, &mut r) {
                assert!(
                    StatePacket::decode(b, n).is_err(),
                    "a state packet with bits flipped was accepted"
                );
            }
        }
        Err(e) => assert!(!finite && matches!(e, PacketError::NonFinite { .. }), "{e}"),
    }
    let t = TorquePacket {
        sequence,
        answers,
        torque,
    };
    let mut buf = [0u8; MAX_TORQUE_SIZE];
    match t.encode(&mut buf) {
        Ok(len) => {
            let back = TorquePacket::decode(&buf[..len], n).expect("a valid torque packet parses");
            assert!(back.sequence == t.sequence && back.answers == t.answers);
            assert!(back
                .torque
                .iter()
                .zip(t.torque.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            let b = &mut buf[..len];
            if flip(b, &mut r) {
                assert!(
                    TorquePacket::decode(b, n).is_err(),
                    "a torque packet with bits flipped was accepted"
                );
            }
        }
        Err(e) => assert!(
            torque.iter().any(|v| !v.is_finite()) && matches!(e, PacketError::NonFinite { .. }),
            "{e}"
        ),
    }
}
