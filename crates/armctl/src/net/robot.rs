//! The controller's end of the link: a [`Robot`] whose readings come over UDP.

use super::packet::{StatePacket, TorquePacket, MAX_STATE_SIZE, MAX_TORQUE_SIZE};
use super::{timed_out, transient, NetError, Rejections};
use crate::signals::{JointVector, Measurement, Robot};
use crate::MAX_DOF;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// How long a waiting `read` sleeps between tries of its socket: 50 µs.
pub const POLL_INTERVAL: Duration = Duration::from_micros(50);

/// How a [`NetworkRobot`] talks to its robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetworkRobotConfig {
    /// The arm's joints (every packet must carry as many).
    pub dof: usize,
    /// The robot's address.
    pub robot: SocketAddr,
    /// The local address to bind; port 0: one the system chooses.
    pub bind: SocketAddr,
    /// The robot's period (the time between its state packets).
    pub period: Duration,
    /// Longest a `read` waits for a new state packet before it returns the last one.
    pub read_timeout: Duration,
    /// A packet that arrives more than this later than the earliest any packet has arrived
    /// relative to the robot's time stamps (the best latency seen) is counted late.
    pub late_after: Duration,
    /// Reads in a row that get no new state packet before `read` reports the link lost.
    pub lost_after: u32,
    /// Longest [`NetworkRobot::connect`] waits for the first state packet.
    pub connect_timeout: Duration,
    /// The instant the measurements' times count from; `None`: the arrival of the first state
    /// packet.
    pub start: Option<Instant>,
}

impl NetworkRobotConfig {
    /// For an arm of `dof` joints at `robot` with a 1 ms period: bound to the unspecified
    /// address of the robot's family with a port the system chooses, reads waiting two periods,
    /// late at half a period over the best latency, the link lost after 50 reads in a row
    /// without a packet (100 ms), 1 s to connect, times from the first packet.
    pub fn new(dof: usize, robot: SocketAddr) -> Self {
        let ip = match robot.ip() {
            IpAddr::V4(a) if a.is_loopback() => IpAddr::V4(Ipv4Addr::LOCALHOST),
            IpAddr::V4(_) => IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            IpAddr::V6(a) if a.is_loopback() => IpAddr::V6(Ipv6Addr::LOCALHOST),
            IpAddr::V6(_) => IpAddr::V6(Ipv6Addr::UNSPECIFIED),
        };
        Self {
            dof,
            robot,
            bind: SocketAddr::new(ip, 0),
            period: Duration::from_millis(1),
            read_timeout: Duration::from_millis(2),
            late_after: Duration::from_micros(500),
            lost_after: 50,
            connect_timeout: Duration::from_secs(1),
            start: None,
        }
    }

    /// The same with another period: the read timeout two periods, late at half a period.
    pub fn with_period(self, period: Duration) -> Self {
        Self {
            period,
            read_timeout: 2 * period,
            late_after: period / 2,
            ..self
        }
    }
}

/// What the link has seen so far, counted from [`NetworkRobot::connect`].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct LinkStats {
    /// Valid state packets accepted (each newer than the one before).
    pub received: u64,
    /// Of them, those a newer one replaced before a `read` returned (queued behind it).
    pub superseded: u64,
    /// Of them, those that came late (see [`NetworkRobotConfig::late_after`]).
    pub late: u64,
    /// State packets never received: the gaps in the sequence numbers accepted.
    pub lost: u64,
    /// State packets with the sequence number of the last one accepted (not used).
    pub duplicates: u64,
    /// State packets with a sequence number below the last one accepted (not used).
    pub out_of_order: u64,
    /// Datagrams the parser refused, per reason (not used).
    pub rejected: Rejections,
    /// Datagrams from an address other than the robot's (not read).
    pub foreign: u64,
    /// Reads that got no new packet within the timeout and returned the last one.
    pub timeouts: u64,
    /// Reads in a row, up to now, that got no new packet.
    pub missing: u32,
    /// Reads that reported the link lost.
    pub link_lost: u64,
    /// Torque packets sent.
    pub sent: u64,
    /// Writes not sent because the brakes were asked for.
    pub withheld: u64,
    /// Receive calls that failed and were retried (an ICMP error for an earlier send, a
    /// signal).
    pub receive_errors: u64,
    /// The largest lateness seen (arrival over the best latency), s.
    pub worst_lateness: f64,
}

/// A robot across a UDP link (see the [module](super)): a [`Robot`] for a controller's loop.
///
/// `read` returns the newest valid state packet, stamped on the controller's clock
/// ([`now`](Self::now), s since the start instant): the robot's time stamp plus the best
/// latency seen, never later than its arrival. A controller updated at `now()` so sees a
/// packet's age: a late or missing one makes its measurement old and
/// the controller's staleness check (`ControllerConfig::stale_after`) faults by itself. When
/// no new packet comes within the read timeout `read` returns the last one again (older each
/// time); after `lost_after` such reads in a row it returns [`NetError::LinkLost`], and goes on
/// doing so until a packet comes. `write` sends the torques answering the state last read.
/// Neither allocates.
pub struct NetworkRobot {
    socket: UdpSocket,
    config: NetworkRobotConfig,
    start: Instant,
    rx: [u8; MAX_STATE_SIZE + 64],
    tx: [u8; MAX_TORQUE_SIZE],
    last: StatePacket,
    last_arrival: Instant,
    measurement: Measurement,
    best_offset: f64,
    offset_time: f64,
    stats: LinkStats,
    torque_sequence: u64,
    quiet: bool,
}

impl NetworkRobot {
    /// Bind, say hello to the robot (a torque packet answering no state, so that it learns
    /// where to send; repeated each read timeout) and wait for its first state packet.
    /// Refused: a joint count out of range, a zero period or timeout, a socket that cannot be
    /// bound; [`NetError::NoState`] when no packet came within the connect timeout.
    pub fn connect(config: NetworkRobotConfig) -> Result<Self, NetError> {
        if config.dof == 0 || config.dof > MAX_DOF {
            return Err(NetError::Config {
                what: "dof",
                reason: "must be between 1 and MAX_DOF",
            });
        }
        if config.period.is_zero()
            || config.read_timeout.is_zero()
            || config.connect_timeout.is_zero()
        {
            return Err(NetError::Config {
                what: "period and timeouts",
                reason: "must be positive",
            });
        }
        if config.lost_after == 0 {
            return Err(NetError::Config {
                what: "lost_after",
                reason: "must be at least 1",
            });
        }
        let socket = UdpSocket::bind(config.bind).map_err(|e| NetError::io("bind", &e))?;
        socket
            .set_nonblocking(true)
            .map_err(|e| NetError::io("set_nonblocking", &e))?;
        let zeros = JointVector::zeros(config.dof).map_err(|_| NetError::Config {
            what: "dof",
            reason: "out of range",
        })?;
        let now = Instant::now();
        let mut me = Self {
            socket,
            config,
            start: config.start.unwrap_or(now),
            rx: [0; MAX_STATE_SIZE + 64],
            tx: [0; MAX_TORQUE_SIZE],
            last: StatePacket {
                sequence: 0,
                time: 0.0,
                position: zeros,
                velocity: zeros,
                brakes: 0,
            },
            last_arrival: now,
            measurement: Measurement {
                time: 0.0,
                position: zeros,
                velocity: zeros,
            },
            best_offset: f64::INFINITY,
            offset_time: 0.0,
            stats: LinkStats::default(),
            torque_sequence: 0,
            quiet: false,
        };
        let give_up = now + config.connect_timeout;
        while Instant::now() < give_up {
            let hello = TorquePacket {
                sequence: 0,
                answers: 0,
                torque: zeros,
            };
            let n = hello.encode(&mut me.tx)?;
            me.socket
                .send_to(&me.tx[..n], config.robot)
                .map_err(|e| NetError::io("send_to", &e))?;
            let wait = (Instant::now() + config.read_timeout).min(give_up);
            if me.receive_until(wait)? {
                if config.start.is_none() {
                    // times count from the first packet's arrival
                    me.start = me.last_arrival;
                    me.best_offset = f64::INFINITY;
                    me.measurement.time = 0.0;
                    me.restamp();
                }
                me.stats.missing = 0;
                return Ok(me);
            }
        }
        Err(NetError::NoState {
            waited: config.connect_timeout,
        })
    }

    /// Seconds since the start instant on the controller's clock: the time to update a
    /// controller at.
    pub fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// The instant times count from.
    pub fn start(&self) -> Instant {
        self.start
    }

    /// The link's counters.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// The last valid state packet, as the robot sent it (its own time stamp).
    pub fn last_state(&self) -> &StatePacket {
        &self.last
    }

    /// The local address of the socket.
    pub fn local_addr(&self) -> Result<SocketAddr, NetError> {
        self.socket
            .local_addr()
            .map_err(|e| NetError::io("local_addr", &e))
    }

    /// Receive until a new valid state packet has come or `until` has passed, then take what
    /// else is queued; whether a new one came. The socket does not block: between tries the
    /// thread sleeps [`POLL_INTERVAL`] (a socket's receive timeout is only as fine as the
    /// kernel's tick, a sleep is finer).
    fn receive_until(&mut self, until: Instant) -> Result<bool, NetError> {
        let mut fresh = false;
        loop {
            match self.socket.recv_from(&mut self.rx) {
                Ok((len, from)) => {
                    if self.accept(len, from, Instant::now()) {
                        if fresh {
                            self.stats.superseded += 1;
                        }
                        fresh = true;
                    }
                }
                Err(e) if timed_out(&e) => {
                    let now = Instant::now();
                    if fresh || now >= until {
                        break;
                    }
                    std::thread::sleep(POLL_INTERVAL.min(until - now));
                }
                Err(e) if transient(&e) => self.stats.receive_errors += 1,
                Err(e) => return Err(NetError::io("recv_from", &e)),
            }
        }
        Ok(fresh)
    }

    /// One datagram of `len` bytes in the receive buffer: whether it is a new valid state.
    fn accept(&mut self, len: usize, from: SocketAddr, arrival: Instant) -> bool {
        if from != self.config.robot {
            self.stats.foreign += 1;
            return false;
        }
        let bytes = &self.rx[..len.min(self.rx.len())];
        let packet = match StatePacket::decode(bytes, self.config.dof) {
            Ok(p) => p,
            Err(e) => {
                self.stats.rejected.count(&e);
                return false;
            }
        };
        if self.stats.received > 0 {
            if packet.sequence == self.last.sequence {
                self.stats.duplicates += 1;
                return false;
            }
            if packet.sequence < self.last.sequence {
                self.stats.out_of_order += 1;
                return false;
            }
            self.stats.lost += packet.sequence - self.last.sequence - 1;
        }
        self.stats.received += 1;
        self.last = packet;
        self.last_arrival = arrival;
        self.restamp();
        true
    }

    /// The measurement of the last packet, stamped on the controller's clock; lateness
    /// counted.
    ///
    /// The stamp is the robot's time stamp plus the smallest offset (arrival − robot time)
    /// seen, the best latency: a packet's age to the controller is then how much later than
    /// the best it came plus the time since. The offset may rise by [`OFFSET_DRIFT`] of the
    /// robot's time elapsed (clock drift); the stamp never goes back.
    fn restamp(&mut self) {
        let at = self
            .last_arrival
            .saturating_duration_since(self.start)
            .as_secs_f64();
        let offset = at - self.last.time;
        let elapsed = (self.last.time - self.offset_time).max(0.0);
        self.best_offset = offset.min(self.best_offset + OFFSET_DRIFT * elapsed);
        self.offset_time = self.last.time;
        let lateness = offset - self.best_offset;
        if lateness > self.config.late_after.as_secs_f64() {
            self.stats.late += 1;
        }
        if lateness > self.stats.worst_lateness {
            self.stats.worst_lateness = lateness;
        }
        let time = (self.last.time + self.best_offset)
            .min(at)
            .max(self.measurement.time);
        self.measurement = Measurement {
            time,
            position: self.last.position,
            velocity: self.last.velocity,
        };
    }
}

/// How fast the best latency may rise, s per s of the robot's time: 0.1 %, above any clock
/// drift, so that a robot whose clock runs slow against the controller's is not seen as ever
/// later.
pub const OFFSET_DRIFT: f64 = 1e-3;

impl Robot for NetworkRobot {
    type Error = NetError;

    fn dof(&self) -> usize {
        self.config.dof
    }

    /// The newest valid state packet within the read timeout; the last one when none came;
    /// [`NetError::LinkLost`] after `lost_after` reads in a row without one.
    fn read(&mut self) -> Result<Measurement, NetError> {
        let until = Instant::now() + self.config.read_timeout;
        if self.receive_until(until)? {
            self.stats.missing = 0;
            return Ok(self.measurement);
        }
        self.stats.timeouts += 1;
        self.stats.missing = self.stats.missing.saturating_add(1);
        if self.stats.missing >= self.config.lost_after {
            self.stats.link_lost += 1;
            return Err(NetError::LinkLost {
                missing: self.stats.missing,
                silent: self.last_arrival.elapsed(),
            });
        }
        Ok(self.measurement)
    }

    /// Send `torque` (N·m, N; one per joint) answering the state last read. Refused: a wrong
    /// length, a torque not finite, a send the system refuses. While the brakes are asked for
    /// nothing is sent.
    fn write(&mut self, torque: &[f64]) -> Result<(), NetError> {
        if torque.len() != self.config.dof {
            return Err(NetError::Length {
                what: "torque",
                expected: self.config.dof,
                got: torque.len(),
            });
        }
        if self.quiet {
            self.stats.withheld += 1;
            return Ok(());
        }
        let torque = JointVector::from_slice(torque).map_err(|_| NetError::Length {
            what: "torque",
            expected: self.config.dof,
            got: torque.len(),
        })?;
        let packet = TorquePacket {
            sequence: self.torque_sequence + 1,
            answers: self.last.sequence,
            torque,
        };
        let n = packet.encode(&mut self.tx)?;
        self.socket
            .send_to(&self.tx[..n], self.config.robot)
            .map_err(|e| NetError::io("send_to", &e))?;
        self.torque_sequence += 1;
        self.stats.sent += 1;
        Ok(())
    }

    /// Whether the last state packet says a brake holds.
    fn brakes_engaged(&self) -> bool {
        self.last.brakes != 0
    }

    /// Engaging: no more torque packets are sent, so the robot's watchdog engages its brakes
    /// within its watchdog time (and keeps them engaged). Releasing: torque packets are sent
    /// again; the robot releases its brakes on the first it applies, unless its watchdog has
    /// already engaged them.
    fn set_brakes(&mut self, engaged: bool) -> Result<(), NetError> {
        self.quiet = engaged;
        Ok(())
    }
}
