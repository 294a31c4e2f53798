//! The link's packets: encoded and parsed back bit for bit; every kind of damage refused with
//! the reason that names it; random bytes never panic a parser; a valid packet with any single
//! bit flipped is refused; neither encoding nor parsing allocates.

use armctl::net::packet::{state_size, torque_size, PREFIX_SIZE};
use armctl::net::{checksum, PacketError, StatePacket, TorquePacket, PROTOCOL_VERSION};
use armctl::signals::JointVector;
use armctl::MAX_DOF;
use proptest::prelude::*;

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

fn state(n: usize) -> StatePacket {
    // awkward numbers: a negative zero, a subnormal, the extremes
    let awkward = [
        -0.0,
        5e-324,
        f64::MAX,
        -f64::MIN_POSITIVE,
        0.1,
        -3.25,
        1e300,
        std::f64::consts::PI,
        -1e-300,
        7.0,
        8.5,
        -9.75,
    ];
    let p = JointVector::from_slice(&awkward[..n]).unwrap();
    let mut v = p;
    v.iter_mut().for_each(|x| *x = -*x * 0.5);
    StatePacket {
        sequence: 0x0102_0304_0506_0708,
        time: 12.345,
        position: p,
        velocity: v,
        brakes: (1 << n) - 1,
    }
}

fn torque(n: usize) -> TorquePacket {
    let t: Vec<f64> = (0..n).map(|i| (i as f64 - 2.5) * 11.125).collect();
    TorquePacket {
        sequence: u64::MAX,
        answers: 42,
        torque: JointVector::from_slice(&t).unwrap(),
    }
}

fn encoded_state(p: &StatePacket) -> Vec<u8> {
    let mut b = vec![0u8; state_size(p.dof())];
    assert_eq!(p.encode(&mut b).unwrap(), b.len());
    b
}

fn encoded_torque(p: &TorquePacket) -> Vec<u8> {
    let mut b = vec![0u8; torque_size(p.dof())];
    assert_eq!(p.encode(&mut b).unwrap(), b.len());
    b
}

/// Recompute the checksum of a packet whose bytes were changed on purpose.
fn reseal(b: &mut [u8]) {
    let n = b.len() - 4;
    let c = checksum(&b[..n]);
    b[n..].copy_from_slice(&c.to_le_bytes());
}

fn bits_equal(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Catches: a field written at one offset and read at another, a byte order mixed up, a
/// float rounded or a negative zero lost on the way.
#[test]
fn packets_round_trip_bit_for_bit() {
    for n in 1..=MAX_DOF {
        let s = state(n);
        let b = encoded_state(&s);
        let back = StatePacket::decode(&b, n).unwrap();
        assert_eq!(back.sequence, s.sequence);
        assert_eq!(back.time.to_bits(), s.time.to_bits());
        assert_eq!(back.brakes, s.brakes);
        assert!(
            bits_equal(&back.position, &s.position) && bits_equal(&back.velocity, &s.velocity),
            "{n} joints"
        );
        assert_eq!(encoded_state(&back), b, "re-encoded");
        let t = torque(n);
        let b = encoded_torque(&t);
        let back = TorquePacket::decode(&b, n).unwrap();
        assert_eq!((back.sequence, back.answers), (t.sequence, t.answers));
        assert!(bits_equal(&back.torque, &t.torque));
        assert_eq!(encoded_torque(&back), b);
    }
}

/// The documented layout, byte by byte, for a 2-joint state packet: catches a layout that
/// round-trips but is not the one documented (docs/network_robot.md).
#[test]
fn the_state_layout_is_the_documented_one() {
    let p = StatePacket {
        sequence: 7,
        time: 0.5,
        position: JointVector::from_array([1.0, -2.0]),
        velocity: JointVector::from_array([0.25, 4.0]),
        brakes: 0b10,
    };
    let b = encoded_state(&p);
    assert_eq!(b.len(), 64);
    assert_eq!(&b[0..4], b"ARMS");
    assert_eq!(&b[4..6], &PROTOCOL_VERSION.to_le_bytes());
    assert_eq!(&b[6..8], &2u16.to_le_bytes());
    assert_eq!(&b[8..16], &7u64.to_le_bytes());
    assert_eq!(&b[16..24], &0.5f64.to_le_bytes());
    assert_eq!(&b[24..28], &2u32.to_le_bytes());
    assert_eq!(&b[28..36], &1.0f64.to_le_bytes());
    assert_eq!(&b[36..44], &(-2.0f64).to_le_bytes());
    assert_eq!(&b[44..52], &0.25f64.to_le_bytes());
    assert_eq!(&b[52..60], &4.0f64.to_le_bytes());
    assert_eq!(&b[60..64], &checksum(&b[..60]).to_le_bytes());
    let t = TorquePacket {
        sequence: 9,
        answers: 7,
        torque: JointVector::from_array([3.0, -1.5]),
    };
    let b = encoded_torque(&t);
    assert_eq!(b.len(), 44);
    assert_eq!(&b[0..4], b"ARMT");
    assert_eq!(&b[6..8], &2u16.to_le_bytes());
    assert_eq!(&b[8..16], &9u64.to_le_bytes());
    assert_eq!(&b[16..24], &7u64.to_le_bytes());
    assert_eq!(&b[24..32], &3.0f64.to_le_bytes());
    assert_eq!(&b[32..40], &(-1.5f64).to_le_bytes());
    assert_eq!(&b[40..44], &checksum(&b[..40]).to_le_bytes());
}

/// The reason a byte flipped at `i` must be refused for.
fn reason_for_byte(i: usize) -> &'static str {
    match i {
        0..4 => "magic",
        4..6 => "version",
        6..8 => "joint_count",
        _ => "checksum",
    }
}

/// Every byte of a valid packet flipped in turn (all its bits): catches a parser that skips a
/// byte when it checks, checks the checksum over the wrong range, or names the wrong reason.
#[test]
fn every_byte_flipped_is_refused_for_its_field() {
    for n in [1, 6, MAX_DOF] {
        let good = encoded_state(&state(n));
        for i in 0..good.len() {
            let mut b = good.clone();
            b[i] ^= 0xFF;
            let e = StatePacket::decode(&b, n).expect_err("a flipped byte");
            assert_eq!(
                e.as_str(),
                reason_for_byte(i),
                "state, {n} joints, byte {i}: {e}"
            );
        }
        let good = encoded_torque(&torque(n));
        for i in 0..good.len() {
            let mut b = good.clone();
            b[i] ^= 0xFF;
            let e = TorquePacket::decode(&b, n).expect_err("a flipped byte");
            assert_eq!(
                e.as_str(),
                reason_for_byte(i),
                "torque, {n} joints, byte {i}: {e}"
            );
        }
    }
}

/// Every shorter length, and one byte more: catches a parser that reads past the end (a
/// panic) or accepts trailing bytes.
#[test]
fn truncated_and_extended_packets_are_refused_for_their_size() {
    let good = encoded_state(&state(6));
    for len in 0..good.len() {
        let e = StatePacket::decode(&good[..len], 6).unwrap_err();
        assert!(
            matches!(e, PacketError::Size { got, expected: 128 } if got == len),
            "{len}: {e:?}"
        );
    }
    let mut longer = good.clone();
    longer.push(0);
    assert_eq!(
        StatePacket::decode(&longer, 6),
        Err(PacketError::Size {
            expected: 128,
            got: 129
        })
    );
    let good = encoded_torque(&torque(6));
    for len in 0..good.len() {
        assert!(
            matches!(
                TorquePacket::decode(&good[..len], 6),
                Err(PacketError::Size { .. })
            ),
            "{len}"
        );
    }
    // a buffer too small to encode into
    let mut small = [0u8; 75];
    assert_eq!(
        torque(6).encode(&mut small),
        Err(PacketError::Size {
            expected: 76,
            got: 75
        })
    );
}

/// A wrong version, magic or joint count with a valid checksum (a peer speaking another
/// protocol, or another arm): each refused for itself, not as a checksum error.
#[test]
fn wrong_version_magic_and_joint_count_are_named() {
    let good = encoded_state(&state(6));
    let mut b = good.clone();
    b[4..6].copy_from_slice(&2u16.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        StatePacket::decode(&b, 6),
        Err(PacketError::Version {
            expected: 1,
            got: 2
        })
    );
    let mut b = good.clone();
    b[0..4].copy_from_slice(b"ARMX");
    reseal(&mut b);
    assert_eq!(
        StatePacket::decode(&b, 6),
        Err(PacketError::Magic {
            expected: *b"ARMS",
            got: *b"ARMX"
        })
    );
    // a torque packet is not a state packet, nor the other way round
    assert!(matches!(
        StatePacket::decode(&encoded_torque(&torque(6)), 6),
        Err(PacketError::Magic { .. })
    ));
    assert!(matches!(
        TorquePacket::decode(&good, 6),
        Err(PacketError::Magic { .. })
    ));
    // another arm's packet
    assert_eq!(
        StatePacket::decode(&good, 5),
        Err(PacketError::JointCount {
            expected: 5,
            got: 6
        })
    );
    for count in [0u16, 13, u16::MAX] {
        let mut b = good.clone();
        b[6..8].copy_from_slice(&count.to_le_bytes());
        reseal(&mut b);
        assert_eq!(
            StatePacket::decode(&b, 6),
            Err(PacketError::JointCount {
                expected: 6,
                got: usize::from(count)
            })
        );
    }
    // an arm of no joints or too many is not an arm the parser expects packets for
    assert!(matches!(
        StatePacket::decode(&good, 0),
        Err(PacketError::JointCount { .. })
    ));
    assert!(matches!(
        TorquePacket::decode(&encoded_torque(&torque(6)), usize::MAX),
        Err(PacketError::JointCount { .. })
    ));
}

/// NaN and infinities in each field, the checksum valid: refused naming the field and joint;
/// the encoders refuse them too. Brake flags beyond the joints are refused.
#[test]
fn non_finite_numbers_and_stray_brake_flags_are_refused() {
    let n = 6;
    let good = encoded_state(&state(n));
    let cases = [
        (16, "time", 0),
        (28 + 8 * 2, "position", 2),
        (28 + 8 * n, "velocity", 0),
        (28 + 8 * (2 * n - 1), "velocity", 5),
    ];
    for (at, field, joint) in cases {
        for bad in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::from_bits(0x7FF0_0000_0000_0001),
        ] {
            let mut b = good.clone();
            b[at..at + 8].copy_from_slice(&bad.to_le_bytes());
            reseal(&mut b);
            assert_eq!(
                StatePacket::decode(&b, n),
                Err(PacketError::NonFinite { field, joint }),
                "{field} {joint}"
            );
        }
    }
    let mut b = encoded_torque(&torque(n));
    b[24 + 8 * 3..24 + 8 * 4].copy_from_slice(&f64::NAN.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        TorquePacket::decode(&b, n),
        Err(PacketError::NonFinite {
            field: "torque",
            joint: 3
        })
    );
    let mut b = good.clone();
    b[24..28].copy_from_slice(&(1u32 << 6).to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        StatePacket::decode(&b, n),
        Err(PacketError::BrakeFlags { got: 64, dof: 6 })
    );
    // the encoders
    let mut buf = [0u8; 256];
    let mut s = state(n);
    s.velocity[4] = f64::NAN;
    assert_eq!(
        s.encode(&mut buf),
        Err(PacketError::NonFinite {
            field: "velocity",
            joint: 4
        })
    );
    let mut s = state(n);
    s.brakes = 1 << 9;
    assert!(matches!(
        s.encode(&mut buf),
        Err(PacketError::BrakeFlags { .. })
    ));
    let mut t = torque(n);
    t.torque[0] = f64::INFINITY;
    assert_eq!(
        t.encode(&mut buf),
        Err(PacketError::NonFinite {
            field: "torque",
            joint: 0
        })
    );
}

/// Encoding and parsing on a thread that counts its allocations: none.
#[test]
fn encoding_and_parsing_do_not_allocate() {
    let s = state(6);
    let t = torque(6);
    let mut buf = [0u8; 256];
    let mut sink = 0u64;
    let before = counting_alloc::allocations();
    for k in 0..1000u64 {
        let n = s.encode(&mut buf).unwrap();
        sink = sink.wrapping_add(StatePacket::decode(&buf[..n], 6).unwrap().sequence);
        sink += StatePacket::decode(&buf[..n - 1], 6).is_err() as u64;
        buf[k as usize % n] ^= 1;
        sink += StatePacket::decode(&buf[..n], 6).is_err() as u64;
        let n = t.encode(&mut buf).unwrap();
        sink += TorquePacket::decode(&buf[..n], 6).unwrap().answers;
    }
    assert_eq!(counting_alloc::allocations() - before, 0);
    assert!(sink > 0);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Arbitrary bytes, any expected joint count: a result, never a panic.
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), dof in 0usize..16) {
        let _ = StatePacket::decode(&bytes, dof);
        let _ = TorquePacket::decode(&bytes, dof);
    }

    /// Arbitrary bytes behind a valid prefix (so the parsers get past the first checks).
    #[test]
    fn random_bodies_never_panic(body in proptest::collection::vec(any::<u8>(), 0..300), n in 1usize..=MAX_DOF) {
        for magic in [b"ARMS", b"ARMT"] {
            let mut b = Vec::with_capacity(PREFIX_SIZE + body.len());
            b.extend_from_slice(magic);
            b.extend_from_slice(&PROTOCOL_VERSION.to_le_bytes());
            b.extend_from_slice(&(n as u16).to_le_bytes());
            b.extend_from_slice(&body);
            let _ = StatePacket::decode(&b, n);
            let _ = TorquePacket::decode(&b, n);
        }
    }

    /// A valid packet of random contents with any one bit flipped: refused (CRC-32 detects
    /// every single-bit error), whichever bit.
    #[test]
    fn a_single_bit_flipped_is_refused(
        n in 1usize..=MAX_DOF,
        values in proptest::collection::vec(-1e6f64..1e6, 2 * MAX_DOF),
        sequence in any::<u64>(),
        answers in any::<u64>(),
        time in 0f64..1e6,
        brakes in any::<u32>(),
        bit in any::<usize>(),
    ) {
        let s = StatePacket {
            sequence,
            time,
            position: JointVector::from_slice(&values[..n]).unwrap(),
            velocity: JointVector::from_slice(&values[MAX_DOF..MAX_DOF + n]).unwrap(),
            brakes: brakes & ((1u32 << n) - 1),
        };
        let mut b = encoded_state(&s);
        prop_assert_eq!(StatePacket::decode(&b, n), Ok(s));
        let i = bit % (8 * b.len());
        b[i / 8] ^= 1 << (i % 8);
        prop_assert!(StatePacket::decode(&b, n).is_err());
        let t = TorquePacket { sequence, answers, torque: JointVector::from_slice(&values[..n]).unwrap() };
        let mut b = encoded_torque(&t);
        prop_assert_eq!(TorquePacket::decode(&b, n), Ok(t));
        let i = bit % (8 * b.len());
        b[i / 8] ^= 1 << (i % 8);
        prop_assert!(TorquePacket::decode(&b, n).is_err());
    }
}
