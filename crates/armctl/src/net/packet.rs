//! The two packets of the link and their fixed little-endian layouts, with an encoder and a
//! parser for each. Nothing here allocates: packets are `Copy` values with their joints inline,
//! encoded into and parsed from caller-owned byte slices.
//!
//! State packet, robot → controller, `32 + 16·n` bytes for `n` joints:
//!
//! | offset      | size | field                                                   |
//! |-------------|------|---------------------------------------------------------|
//! | 0           | 4    | magic, the ASCII bytes `ARMS`                           |
//! | 4           | 2    | protocol version, u16 ([`PROTOCOL_VERSION`])            |
//! | 6           | 2    | joint count `n`, u16, 1 to [`MAX_DOF`]                  |
//! | 8           | 8    | sequence number, u64                                    |
//! | 16          | 8    | the robot's time stamp, f64, s                          |
//! | 24          | 4    | brake flags, u32: bit `i` set when joint `i`'s brake holds; bits `n` and up zero |
//! | 28          | 8·n  | joint positions, f64, rad (m)                           |
//! | 28 + 8·n    | 8·n  | joint velocities, f64, rad/s (m/s)                      |
//! | 28 + 16·n   | 4    | CRC-32 of bytes 0 to 27 + 16·n, u32                     |
//!
//! Torque packet, controller → robot, `28 + 8·n` bytes:
//!
//! | offset      | size | field                                                   |
//! |-------------|------|---------------------------------------------------------|
//! | 0           | 4    | magic, the ASCII bytes `ARMT`                           |
//! | 4           | 2    | protocol version, u16                                   |
//! | 6           | 2    | joint count `n`, u16                                    |
//! | 8           | 8    | sequence number, u64                                    |
//! | 16          | 8    | sequence number of the state packet it answers, u64 (0: none yet, a hello) |
//! | 24          | 8·n  | joint torques, f64, N·m (N)                             |
//! | 24 + 8·n    | 4    | CRC-32 of bytes 0 to 23 + 8·n, u32                      |
//!
//! The CRC is CRC-32/ISO-HDLC (the one of Ethernet, zip and PNG: reflected polynomial
//! 0xEDB88320, initial value and final xor 0xFFFFFFFF), written little-endian.
//!
//! A parser checks, in this order: that the bytes hold at least the 8-byte prefix, the magic,
//! the version, the joint count (1 to [`MAX_DOF`] and the one expected), the exact size, the
//! checksum, then the contents (every number finite, no brake flag beyond the joints). The
//! first failure is the error: a corrupted byte in the prefix is named for its field, one
//! anywhere else is a checksum error.

use crate::signals::JointVector;
use crate::MAX_DOF;

/// The version this crate speaks; a packet of another version is refused.
pub const PROTOCOL_VERSION: u16 = 1;
/// The first four bytes of a state packet.
pub const STATE_MAGIC: [u8; 4] = *b"ARMS";
/// The first four bytes of a torque packet.
pub const TORQUE_MAGIC: [u8; 4] = *b"ARMT";
/// Bytes of a state packet of `MAX_DOF` joints, the largest there is.
pub const MAX_STATE_SIZE: usize = state_size(MAX_DOF);
/// Bytes of a torque packet of `MAX_DOF` joints, the largest there is.
pub const MAX_TORQUE_SIZE: usize = torque_size(MAX_DOF);
/// Bytes of the prefix every packet starts with (magic, version, joint count).
pub const PREFIX_SIZE: usize = 8;

/// Bytes of a state packet of `dof` joints.
pub const fn state_size(dof: usize) -> usize {
    dof.saturating_mul(16).saturating_add(32)
}

/// Bytes of a torque packet of `dof` joints.
pub const fn torque_size(dof: usize) -> usize {
    dof.saturating_mul(8).saturating_add(28)
}

/// Why a packet was refused (or could not be encoded).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PacketError {
    /// The bytes are not as many as the packet needs (or, encoding, the buffer is too small).
    #[error("{got} bytes, {expected} were expected")]
    Size {
        /// Bytes needed.
        expected: usize,
        /// Bytes given.
        got: usize,
    },
    /// The first four bytes are not the packet's magic.
    #[error("magic {got:02x?}, {expected:02x?} was expected")]
    Magic {
        /// The magic expected.
        expected: [u8; 4],
        /// The bytes found.
        got: [u8; 4],
    },
    /// A protocol version other than [`PROTOCOL_VERSION`].
    #[error("protocol version {got}, {expected} was expected")]
    Version {
        /// The version spoken here.
        expected: u16,
        /// The version found.
        got: u16,
    },
    /// A joint count of 0, above [`MAX_DOF`], or not the arm's.
    #[error("{got} joints, the arm has {expected}")]
    JointCount {
        /// The arm's joints.
        expected: usize,
        /// The count found.
        got: usize,
    },
    /// The checksum does not match the bytes before it.
    #[error("checksum {got:#010x}, the bytes give {computed:#010x}")]
    Checksum {
        /// The checksum in the packet.
        got: u32,
        /// The checksum of its bytes.
        computed: u32,
    },
    /// A number that is NaN or infinite.
    #[error("{field} of joint {joint} is not a finite number")]
    NonFinite {
        /// Which field: "time", "position", "velocity" or "torque".
        field: &'static str,
        /// Its joint (0 for the time stamp).
        joint: usize,
    },
    /// Brake flags set for joints the arm does not have.
    #[error("brake flags {got:#x} name joints beyond the arm's {dof}")]
    BrakeFlags {
        /// The flags found.
        got: u32,
        /// The arm's joints.
        dof: usize,
    },
}

impl PacketError {
    /// The reason's name, lower case with underscores: "size", "magic", "version",
    /// "joint_count", "checksum", "non_finite", "brake_flags".
    pub fn as_str(&self) -> &'static str {
        match self {
            PacketError::Size { .. } => "size",
            PacketError::Magic { .. } => "magic",
            PacketError::Version { .. } => "version",
            PacketError::JointCount { .. } => "joint_count",
            PacketError::Checksum { .. } => "checksum",
            PacketError::NonFinite { .. } => "non_finite",
            PacketError::BrakeFlags { .. } => "brake_flags",
        }
    }
}

/// Refused packets, one count per reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Rejections {
    /// Wrong size ([`PacketError::Size`]).
    pub size: u64,
    /// Wrong magic.
    pub magic: u64,
    /// Wrong protocol version.
    pub version: u64,
    /// Wrong joint count.
    pub joint_count: u64,
    /// Checksum mismatch.
    pub checksum: u64,
    /// A number not finite.
    pub non_finite: u64,
    /// Brake flags beyond the joints.
    pub brake_flags: u64,
}

impl Rejections {
    /// Count one refusal.
    pub fn count(&mut self, e: &PacketError) {
        let c = match e {
            PacketError::Size { .. } => &mut self.size,
            PacketError::Magic { .. } => &mut self.magic,
            PacketError::Version { .. } => &mut self.version,
            PacketError::JointCount { .. } => &mut self.joint_count,
            PacketError::Checksum { .. } => &mut self.checksum,
            PacketError::NonFinite { .. } => &mut self.non_finite,
            PacketError::BrakeFlags { .. } => &mut self.brake_flags,
        };
        *c += 1;
    }

    /// All refusals together.
    pub fn total(&self) -> u64 {
        self.size
            + self.magic
            + self.version
            + self.joint_count
            + self.checksum
            + self.non_finite
            + self.brake_flags
    }
}

const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// CRC-32/ISO-HDLC of `bytes` (the packets' checksum).
pub fn checksum(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c = CRC_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(a)
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    f64::from_bits(u64_at(b, at))
}

/// The checks every packet shares up to its checksum; the joint count on success.
fn check_frame(
    bytes: &[u8],
    magic: [u8; 4],
    dof: usize,
    size: fn(usize) -> usize,
) -> Result<usize, PacketError> {
    if bytes.len() < PREFIX_SIZE {
        return Err(PacketError::Size {
            expected: size(dof),
            got: bytes.len(),
        });
    }
    let got = [bytes[0], bytes[1], bytes[2], bytes[3]];
    if got != magic {
        return Err(PacketError::Magic {
            expected: magic,
            got,
        });
    }
    let version = u16_at(bytes, 4);
    if version != PROTOCOL_VERSION {
        return Err(PacketError::Version {
            expected: PROTOCOL_VERSION,
            got: version,
        });
    }
    let n = usize::from(u16_at(bytes, 6));
    if n == 0 || n > MAX_DOF || n != dof {
        return Err(PacketError::JointCount {
            expected: dof,
            got: n,
        });
    }
    let expected = size(n);
    if bytes.len() != expected {
        return Err(PacketError::Size {
            expected,
            got: bytes.len(),
        });
    }
    let body = expected - 4;
    let got = u32_at(bytes, body);
    let computed = checksum(&bytes[..body]);
    if got != computed {
        return Err(PacketError::Checksum { got, computed });
    }
    Ok(n)
}

fn check_out(buf: &[u8], dof: usize, size: usize) -> Result<(), PacketError> {
    if dof == 0 || dof > MAX_DOF {
        return Err(PacketError::JointCount {
            expected: dof,
            got: dof,
        });
    }
    if buf.len() < size {
        return Err(PacketError::Size {
            expected: size,
            got: buf.len(),
        });
    }
    Ok(())
}

fn finite(field: &'static str, values: &[f64]) -> Result<(), PacketError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(joint) => Err(PacketError::NonFinite { field, joint }),
        None => Ok(()),
    }
}

fn put_prefix(buf: &mut [u8], magic: [u8; 4], n: usize, sequence: u64) {
    buf[0..4].copy_from_slice(&magic);
    buf[4..6].copy_from_slice(&PROTOCOL_VERSION.to_le_bytes());
    buf[6..8].copy_from_slice(&(n as u16).to_le_bytes());
    buf[8..16].copy_from_slice(&sequence.to_le_bytes());
}

fn put_f64s(buf: &mut [u8], at: usize, values: &[f64]) {
    for (i, v) in values.iter().enumerate() {
        buf[at + 8 * i..at + 8 * i + 8].copy_from_slice(&v.to_le_bytes());
    }
}

fn get_f64s(
    bytes: &[u8],
    at: usize,
    n: usize,
    field: &'static str,
) -> Result<JointVector, PacketError> {
    let mut v = JointVector::zeros(n).map_err(|_| PacketError::JointCount {
        expected: n,
        got: n,
    })?;
    for (i, x) in v.iter_mut().enumerate() {
        *x = f64_at(bytes, at + 8 * i);
        if !x.is_finite() {
            return Err(PacketError::NonFinite { field, joint: i });
        }
    }
    Ok(v)
}

/// The robot's state at one period, as the robot sends it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatePacket {
    /// Sequence number: the robot's period count, from 1, one more each period.
    pub sequence: u64,
    /// The robot's time stamp of the reading, s (its own clock).
    pub time: f64,
    /// Joint positions, rad (m); its length is the joint count.
    pub position: JointVector,
    /// Joint velocities, rad/s (m/s); as many as the positions.
    pub velocity: JointVector,
    /// Bit `i` set when joint `i`'s brake holds.
    pub brakes: u32,
}

impl StatePacket {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.position.dof()
    }

    /// Write the packet into the start of `buf`; the bytes written ([`state_size`]). Refused:
    /// a buffer too small, positions and velocities of different lengths, a number not
    /// finite, brake flags beyond the joints.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, PacketError> {
        let n = self.dof();
        let size = state_size(n);
        check_out(buf, n, size)?;
        if self.velocity.dof() != n {
            return Err(PacketError::JointCount {
                expected: n,
                got: self.velocity.dof(),
            });
        }
        if !self.time.is_finite() {
            return Err(PacketError::NonFinite {
                field: "time",
                joint: 0,
            });
        }
        finite("position", &self.position)?;
        finite("velocity", &self.velocity)?;
        if n < 32 && self.brakes >> n != 0 {
            return Err(PacketError::BrakeFlags {
                got: self.brakes,
                dof: n,
            });
        }
        put_prefix(buf, STATE_MAGIC, n, self.sequence);
        buf[16..24].copy_from_slice(&self.time.to_le_bytes());
        buf[24..28].copy_from_slice(&self.brakes.to_le_bytes());
        put_f64s(buf, 28, &self.position);
        put_f64s(buf, 28 + 8 * n, &self.velocity);
        let crc = checksum(&buf[..size - 4]);
        buf[size - 4..size].copy_from_slice(&crc.to_le_bytes());
        Ok(size)
    }

    /// Parse exactly one state packet of an arm of `dof` joints from `bytes` (the whole
    /// datagram); the first check that fails is the error (see the [module](self)).
    pub fn decode(bytes: &[u8], dof: usize) -> Result<Self, PacketError> {
        let n = check_frame(bytes, STATE_MAGIC, dof, state_size)?;
        let sequence = u64_at(bytes, 8);
        let time = f64_at(bytes, 16);
        if !time.is_finite() {
            return Err(PacketError::NonFinite {
                field: "time",
                joint: 0,
            });
        }
        let brakes = u32_at(bytes, 24);
        let position = get_f64s(bytes, 28, n, "position")?;
        let velocity = get_f64s(bytes, 28 + 8 * n, n, "velocity")?;
        if n < 32 && brakes >> n != 0 {
            return Err(PacketError::BrakeFlags {
                got: brakes,
                dof: n,
            });
        }
        Ok(Self {
            sequence,
            time,
            position,
            velocity,
            brakes,
        })
    }
}

/// The torques a controller commands, answering one state packet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorquePacket {
    /// Sequence number: the controller's count of torque packets, from 1.
    pub sequence: u64,
    /// Sequence number of the state packet these torques answer; 0 when none has been
    /// received (a hello: it tells the robot where to send, and is not applied).
    pub answers: u64,
    /// Joint torques, N·m (N); its length is the joint count.
    pub torque: JointVector,
}

impl TorquePacket {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.torque.dof()
    }

    /// Write the packet into the start of `buf`; the bytes written ([`torque_size`]). Refused:
    /// a buffer too small, a torque not finite.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, PacketError> {
        let n = self.dof();
        let size = torque_size(n);
        check_out(buf, n, size)?;
        finite("torque", &self.torque)?;
        put_prefix(buf, TORQUE_MAGIC, n, self.sequence);
        buf[16..24].copy_from_slice(&self.answers.to_le_bytes());
        put_f64s(buf, 24, &self.torque);
        let crc = checksum(&buf[..size - 4]);
        buf[size - 4..size].copy_from_slice(&crc.to_le_bytes());
        Ok(size)
    }

    /// Parse exactly one torque packet of an arm of `dof` joints from `bytes` (the whole
    /// datagram); the first check that fails is the error (see the [module](self)).
    pub fn decode(bytes: &[u8], dof: usize) -> Result<Self, PacketError> {
        let n = check_frame(bytes, TORQUE_MAGIC, dof, torque_size)?;
        let sequence = u64_at(bytes, 8);
        let answers = u64_at(bytes, 16);
        let torque = get_f64s(bytes, 24, n, "torque")?;
        Ok(Self {
            sequence,
            answers,
            torque,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checksum_is_crc32_iso_hdlc() {
        // the catalogue's check value
        assert_eq!(checksum(b"123456789"), 0xCBF4_3926);
        assert_eq!(checksum(b""), 0);
    }

    #[test]
    fn sizes_match_the_layout() {
        assert_eq!(state_size(6), 128);
        assert_eq!(torque_size(6), 76);
    }
}
