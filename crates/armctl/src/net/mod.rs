//! A robot over the wire: the real-time UDP link real arms are driven by, with the built-in
//! plant as the robot.
//!
//! Each period the robot sends a [state packet](StatePacket) (its joints' positions and
//! velocities, its brakes, its time) and the controller answers with a [torque
//! packet](TorquePacket). Both have a fixed little-endian layout with a CRC-32 (see
//! [`packet`]); the parsers refuse every malformed packet with a typed [`PacketError`] and
//! allocate nothing.
//!
//! * [`RobotServer`] is the robot: it runs a [`Plant`](crate::sim::Plant) at its period on
//!   absolute deadlines, sends its state, applies the newest valid torque packet and engages
//!   the brakes when none has come for its watchdog time; it can drop and delay a chosen
//!   fraction of its state packets, to try a controller on a bad link. `armctl robot-sim`
//!   runs one.
//! * [`NetworkRobot`] is the controller's end, a [`Robot`](crate::signals::Robot): `read`
//!   waits for the next state packet and stamps it on the controller's clock, so that the
//!   controller's own staleness and missed-tick checks see a late or lost packet; `write`
//!   sends the torques answering the state last read.
//!
//! Sequence rules, on both ends: a packet whose sequence number is not above the last one
//! accepted is a duplicate (equal) or out of order (below); it is counted and not applied.
//!
//! `docs/network_robot.md` describes the protocol, the rules and the counters in full.

pub mod packet;
mod robot;
mod server;

pub use packet::{checksum, PacketError, Rejections, StatePacket, TorquePacket, PROTOCOL_VERSION};
pub use robot::{LinkStats, NetworkRobot, NetworkRobotConfig};
pub use server::{RobotConfig, RobotReport, RobotServer, DEFAULT_WATCHDOG, DELAY_SLOTS, MAX_DELAY};

/// Why a link operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum NetError {
    /// A socket call failed.
    #[error("{what}: {kind}")]
    Io {
        /// Which call.
        what: &'static str,
        /// The operating system's reason.
        kind: std::io::ErrorKind,
    },
    /// No valid state packet for `missing` reads in a row (each waiting up to the read
    /// timeout): the robot is gone.
    #[error(
        "link lost: no state packet for {missing} reads in a row ({silent:?} since the last one)"
    )]
    LinkLost {
        /// Reads in a row that got no new packet.
        missing: u32,
        /// Time since the last valid state packet arrived.
        silent: std::time::Duration,
    },
    /// No state packet came while connecting.
    #[error("no state packet from the robot within {waited:?}")]
    NoState {
        /// How long was waited.
        waited: std::time::Duration,
    },
    /// A packet could not be encoded (a torque not finite, a joint count out of range).
    #[error("packet: {0}")]
    Packet(#[from] PacketError),
    /// A command of the wrong length.
    #[error("{what} has {got} entries, the arm has {expected} joints")]
    Length {
        /// Which argument.
        what: &'static str,
        /// The arm's joints.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A setting out of range.
    #[error("{what}: {reason}")]
    Config {
        /// Which setting.
        what: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
}

impl NetError {
    pub(crate) fn io(what: &'static str, e: &std::io::Error) -> Self {
        NetError::Io {
            what,
            kind: e.kind(),
        }
    }
}

/// Whether a receive error means only that nothing arrived in time.
pub(crate) fn timed_out(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
    )
}

/// Whether a receive error is one a UDP socket reports for an earlier datagram (an ICMP error
/// answering a send, a signal) and that the next receive may succeed after.
pub(crate) fn transient(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::ConnectionRefused
            | std::io::ErrorKind::ConnectionReset
            | std::io::ErrorKind::Interrupted
    )
}
