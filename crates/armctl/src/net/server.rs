//! The robot's end of the link: a plant run at its period, its state sent each period, the
//! newest valid torque packet applied, and a watchdog.

use super::packet::{StatePacket, TorquePacket, MAX_STATE_SIZE, MAX_TORQUE_SIZE};
use super::{timed_out, transient, NetError, Rejections};
use crate::signals::JointVector;
use crate::sim::{NoiseSource, Plant};
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The watchdog time used when none is given: 20 ms.
pub const DEFAULT_WATCHDOG: Duration = Duration::from_millis(20);

/// How a [`RobotServer`] runs. The period is the plant's (`PlantConfig::dt`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotConfig {
    /// Longest time without a valid torque packet before the brakes are engaged, once the
    /// first one has come ([`DEFAULT_WATCHDOG`] by default).
    pub watchdog: Duration,
    /// How long to run; `None`: until the stop flag is raised.
    pub duration: Option<Duration>,
    /// Where the state packets go; `None`: to the sender of the first valid torque packet
    /// (a hello or a command). Packets from any other address are counted and ignored.
    pub peer: Option<SocketAddr>,
    /// Fraction of the state packets not sent, chosen at random (drop injection), 0 to 1.
    pub drop: f64,
    /// Fraction of the state packets (of those not dropped) held back and sent
    /// [`delay_by`](Self::delay_by) later, chosen at random (delay injection), 0 to 1. A delay
    /// past the next period makes them arrive after newer ones: out of order.
    pub delay: f64,
    /// How long a delayed state packet is held, at most [`MAX_DELAY`]. It goes out at the first
    /// period start at or after its time, so at whole periods.
    pub delay_by: Duration,
    /// Seed of the drop and delay injections' random choices: the same seed drops and delays
    /// the same periods.
    pub seed: u64,
}

/// The longest [`RobotConfig::delay_by`]: 1 s.
pub const MAX_DELAY: Duration = Duration::from_secs(1);

/// State packets that can be held back at once (delay injection); one more is sent on time
/// and counted ([`RobotReport::delay_overflows`]).
pub const DELAY_SLOTS: usize = 64;

impl Default for RobotConfig {
    /// The default watchdog, no duration, no fixed peer, nothing dropped or delayed.
    fn default() -> Self {
        Self {
            watchdog: DEFAULT_WATCHDOG,
            duration: None,
            peer: None,
            drop: 0.0,
            delay: 0.0,
            delay_by: Duration::ZERO,
            seed: 0,
        }
    }
}

/// What a [`RobotServer`] saw and did, reported when it stops. Times are s since it started.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RobotReport {
    /// The plant's period, s.
    pub period: f64,
    /// Periods run (plant steps).
    pub periods: u64,
    /// State packets sent.
    pub states_sent: u64,
    /// State packets not sent by the drop injection.
    pub states_dropped: u64,
    /// State packets held back by the delay injection (each sent later, and then counted in
    /// `states_sent`, unless the run ended first).
    pub states_delayed: u64,
    /// Of them, those still held when the run ended (never sent).
    pub delayed_unsent: u64,
    /// State packets chosen for a delay but sent on time, all [`DELAY_SLOTS`] being taken.
    pub delay_overflows: u64,
    /// State packets not sent because no peer was known yet.
    pub states_unaddressed: u64,
    /// Sends the operating system refused.
    pub send_errors: u64,
    /// Valid torque packets applied.
    pub torques_applied: u64,
    /// Hellos received (torque packets answering no state: they name the peer, nothing else).
    pub hellos: u64,
    /// Packets refused by the parser, per reason.
    pub rejected: Rejections,
    /// Torque packets whose sequence number equals the last one accepted (not applied).
    pub duplicates: u64,
    /// Torque packets whose sequence number is below the last one accepted (replayed or old;
    /// not applied).
    pub out_of_order: u64,
    /// Torque packets answering a state packet not yet sent (not applied).
    pub bad_answers: u64,
    /// Valid torque packets that came after the watchdog engaged the brakes (not applied).
    pub after_watchdog: u64,
    /// Packets from an address other than the peer's (not read).
    pub foreign: u64,
    /// Receive calls that failed (an ICMP error for an earlier send, a signal).
    pub receive_errors: u64,
    /// Periods begun more than one period after their deadline.
    pub overruns: u64,
    /// Times the server was so far behind (over ten periods) that it set its deadlines afresh.
    pub resyncs: u64,
    /// Times the watchdog engaged the brakes: 0 or 1 (it stays engaged).
    pub watchdog_trips: u64,
    /// When the watchdog engaged the brakes, s.
    pub watchdog_engaged_at: Option<f64>,
    /// When the first torque packet was applied (the brakes released), s.
    pub first_torque_at: Option<f64>,
    /// When the last torque packet applied arrived, s.
    pub last_torque_at: Option<f64>,
    /// Whether any brake holds at the end.
    pub brakes_engaged: bool,
    /// Wall time run, s.
    pub elapsed: f64,
    /// The plant's time at the end, s.
    pub plant_time: f64,
    /// The peer's address, once known.
    pub peer: Option<String>,
    /// The plant's joint positions at the end, rad (m): the true ones, not the sensors'.
    pub position: Vec<f64>,
}

/// The robot: a [`Plant`] behind a UDP socket (see the [module](super)).
///
/// Each period it sends a state packet (sequence number = the period's count from 1, the
/// plant's time and sensor readings, its brakes), sleeps to the period's deadline (absolute:
/// the start instant plus whole periods), takes the torque packets that came meanwhile and
/// steps the plant with the newest valid torques. The brakes hold until the first valid torque
/// packet releases them; once one has come, the watchdog engages them at the last period's end
/// before the watchdog time since the last valid packet would pass — between the watchdog time
/// less a period and the watchdog time after it was taken (a packet is taken at the period's
/// end, so up to a period after it arrived), but for the operating system's lateness — and
/// the torques become zero for the rest of the run. A watchdog time shorter than the period
/// would brake at once: refused.
pub struct RobotServer {
    socket: UdpSocket,
    plant: Plant,
    config: RobotConfig,
    period: Duration,
}

impl RobotServer {
    /// A server for `plant` on a socket bound to `addr` (port 0: one the system chooses).
    /// Refused: a watchdog time not longer than the plant's period, a drop fraction outside 0
    /// to 1, a plant period not finite and positive, a socket that cannot be bound.
    pub fn bind(plant: Plant, addr: SocketAddr, config: RobotConfig) -> Result<Self, NetError> {
        let dt = plant.config().dt;
        if !(dt.is_finite() && dt > 0.0 && dt < 1e3) {
            return Err(NetError::Config {
                what: "period",
                reason: "must be finite and positive",
            });
        }
        if config.watchdog.as_secs_f64() <= dt {
            return Err(NetError::Config {
                what: "watchdog",
                reason: "must be longer than the plant's period",
            });
        }
        if !(0.0..=1.0).contains(&config.drop) {
            return Err(NetError::Config {
                what: "drop",
                reason: "must be between 0 and 1",
            });
        }
        if !(0.0..=1.0).contains(&config.delay) {
            return Err(NetError::Config {
                what: "delay",
                reason: "must be between 0 and 1",
            });
        }
        if config.delay_by > MAX_DELAY {
            return Err(NetError::Config {
                what: "delay_by",
                reason: "must be at most 1 s",
            });
        }
        let socket = UdpSocket::bind(addr).map_err(|e| NetError::io("bind", &e))?;
        socket
            .set_nonblocking(true)
            .map_err(|e| NetError::io("set_nonblocking", &e))?;
        Ok(Self {
            socket,
            plant,
            config,
            period: Duration::from_secs_f64(dt),
        })
    }

    /// The address the socket is bound to.
    pub fn local_addr(&self) -> Result<SocketAddr, NetError> {
        self.socket
            .local_addr()
            .map_err(|e| NetError::io("local_addr", &e))
    }

    /// The period, the plant's `dt`.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The plant, the server done with.
    pub fn into_plant(self) -> Plant {
        self.plant
    }

    /// Run until the configured duration has passed or `stop` is raised; the report. Fails
    /// only when a socket call fails in a way that does not pass (a receive error other than
    /// a timeout, a refused datagram or a signal).
    pub fn run(&mut self, stop: &AtomicBool) -> Result<RobotReport, NetError> {
        let dof = self.plant.dof();
        let mut rx = [0u8; MAX_TORQUE_SIZE + 64];
        let mut tx = [0u8; MAX_STATE_SIZE];
        let mut rng = NoiseSource::new(self.config.seed);
        let mut torque = JointVector::zeros(dof).map_err(|_| NetError::Config {
            what: "plant",
            reason: "joint count out of range",
        })?;
        let zeros = torque;
        let mut s = Session::new(self.config.peer);
        let mut held = Held::new();
        let start = Instant::now();
        let since = |i: Instant| i.saturating_duration_since(start).as_secs_f64();
        let mut deadline = start;
        let mut sequence = 0u64;
        loop {
            if stop.load(Ordering::Relaxed)
                || self.config.duration.is_some_and(|d| start.elapsed() >= d)
            {
                break;
            }
            // this period's state
            sequence += 1;
            let m = self.plant.measure();
            let st = &self.plant.state();
            let brakes = (0..dof)
                .filter(|&i| st.brake_engaged[i])
                .fold(0u32, |b, i| b | 1 << i);
            let packet = StatePacket {
                sequence,
                time: st.time,
                position: m.position,
                velocity: m.velocity,
                brakes,
            };
            s.last_state = sequence;
            let mut chance = |p: f64| {
                p > 0.0 && ((rng.next_u64() >> 11) as f64) * (1.0 / (1u64 << 53) as f64) < p
            };
            let drop = chance(self.config.drop);
            let delay = !drop && chance(self.config.delay);
            // the held packets due by now go first, oldest first
            let now = Instant::now();
            if let Some(peer) = s.peer {
                held.release(now, |bytes| match self.socket.send_to(bytes, peer) {
                    Ok(_) => s.report.states_sent += 1,
                    Err(_) => s.report.send_errors += 1,
                });
            }
            match s.peer {
                _ if drop => s.report.states_dropped += 1,
                None => s.report.states_unaddressed += 1,
                Some(peer) => match packet.encode(&mut tx) {
                    Ok(n) if delay && held.hold(now + self.config.delay_by, &tx[..n]) => {
                        s.report.states_delayed += 1
                    }
                    Ok(n) => {
                        if delay {
                            s.report.delay_overflows += 1;
                        }
                        match self.socket.send_to(&tx[..n], peer) {
                            Ok(_) => s.report.states_sent += 1,
                            Err(_) => s.report.send_errors += 1,
                        }
                    }
                    // a sensor reading not finite: nothing a controller could use
                    Err(_) => s.report.send_errors += 1,
                },
            }
            // sleep to the deadline (a socket's receive timeout is only as fine as the
            // kernel's tick), then take every torque packet that came meanwhile
            deadline += self.period;
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            }
            loop {
                match self.socket.recv_from(&mut rx) {
                    Ok((len, from)) => {
                        let arrival = Instant::now();
                        if let Some(t) = s.accept(&rx[..len], from, dof) {
                            if s.tripped {
                                s.report.after_watchdog += 1;
                                continue;
                            }
                            torque = t;
                            s.report.torques_applied += 1;
                            s.report.last_torque_at = Some(since(arrival));
                            s.last_torque = Some(arrival);
                            if s.report.first_torque_at.is_none() {
                                s.report.first_torque_at = Some(since(arrival));
                                self.plant.set_brakes(false);
                            }
                        }
                    }
                    Err(e) if timed_out(&e) => break,
                    Err(e) if transient(&e) => s.report.receive_errors += 1,
                    Err(e) => return Err(NetError::io("recv_from", &e)),
                }
            }
            // the watchdog, once armed
            let now = Instant::now();
            if let (false, Some(last)) = (s.tripped, s.last_torque) {
                // engage at the last check before the silence would pass the watchdog time (the
                // next check is a period on): braked within the watchdog time, never later
                if now.saturating_duration_since(last) + self.period > self.config.watchdog {
                    s.tripped = true;
                    s.report.watchdog_trips += 1;
                    s.report.watchdog_engaged_at = Some(since(now));
                    self.plant.set_brakes(true);
                }
            }
            if s.tripped {
                torque = zeros;
            }
            if self.plant.step(&torque).is_err() {
                // a command the plant refuses (none a valid packet carries): the arm gets none
                let _ = self.plant.step(&zeros);
            }
            s.report.periods += 1;
            // behind the deadlines
            let late = Instant::now().saturating_duration_since(deadline);
            if late > self.period {
                s.report.overruns += 1;
                if late > 10 * self.period {
                    s.report.resyncs += 1;
                    deadline = Instant::now();
                }
            }
        }
        let st = self.plant.state();
        let mut r = s.report;
        r.delayed_unsent = held.len() as u64;
        r.period = self.period.as_secs_f64();
        r.brakes_engaged = st.brake_engaged[..dof].iter().any(|b| *b);
        r.elapsed = start.elapsed().as_secs_f64();
        r.plant_time = st.time;
        r.peer = s.peer.map(|p| p.to_string());
        r.position = st.position[..dof].to_vec();
        Ok(r)
    }
}

/// The state packets held back by the delay injection: a fixed ring, oldest first, each with
/// the instant it is due (no allocation in the loop).
struct Held {
    slots: [(Instant, usize, [u8; MAX_STATE_SIZE]); DELAY_SLOTS],
    first: usize,
    len: usize,
}

impl Held {
    fn new() -> Self {
        Self {
            slots: [(Instant::now(), 0, [0u8; MAX_STATE_SIZE]); DELAY_SLOTS],
            first: 0,
            len: 0,
        }
    }

    fn len(&self) -> usize {
        self.len
    }

    /// Hold `bytes` until `due`; false when every slot is taken. The delay is the same for
    /// every packet, so the ring stays in order of due time.
    fn hold(&mut self, due: Instant, bytes: &[u8]) -> bool {
        if self.len == DELAY_SLOTS || bytes.len() > MAX_STATE_SIZE {
            return false;
        }
        let slot = &mut self.slots[(self.first + self.len) % DELAY_SLOTS];
        slot.0 = due;
        slot.1 = bytes.len();
        slot.2[..bytes.len()].copy_from_slice(bytes);
        self.len += 1;
        true
    }

    /// Hand every packet due by `now` to `send`, oldest first.
    fn release(&mut self, now: Instant, mut send: impl FnMut(&[u8])) {
        while self.len > 0 {
            let (due, n, ref bytes) = self.slots[self.first];
            if due > now {
                break;
            }
            send(&bytes[..n]);
            self.first = (self.first + 1) % DELAY_SLOTS;
            self.len -= 1;
        }
    }
}

/// The counters and the sequence state of one run.
struct Session {
    report: RobotReport,
    peer: Option<SocketAddr>,
    last_state: u64,
    last_torque_seq: Option<u64>,
    last_torque: Option<Instant>,
    tripped: bool,
}

impl Session {
    fn new(peer: Option<SocketAddr>) -> Self {
        let report = RobotReport {
            period: 0.0,
            periods: 0,
            states_sent: 0,
            states_dropped: 0,
            states_delayed: 0,
            delayed_unsent: 0,
            delay_overflows: 0,
            states_unaddressed: 0,
            send_errors: 0,
            torques_applied: 0,
            hellos: 0,
            rejected: Rejections::default(),
            duplicates: 0,
            out_of_order: 0,
            bad_answers: 0,
            after_watchdog: 0,
            foreign: 0,
            receive_errors: 0,
            overruns: 0,
            resyncs: 0,
            watchdog_trips: 0,
            watchdog_engaged_at: None,
            first_torque_at: None,
            last_torque_at: None,
            brakes_engaged: false,
            elapsed: 0.0,
            plant_time: 0.0,
            peer: None,
            position: Vec::new(),
        };
        Self {
            report,
            peer,
            last_state: 0,
            last_torque_seq: None,
            last_torque: None,
            tripped: false,
        }
    }

    /// One datagram: its torques when it is a valid command in sequence, counted otherwise.
    fn accept(&mut self, bytes: &[u8], from: SocketAddr, dof: usize) -> Option<JointVector> {
        if self.peer.is_some_and(|p| p != from) {
            self.report.foreign += 1;
            return None;
        }
        let packet = match TorquePacket::decode(bytes, dof) {
            Ok(p) => p,
            Err(e) => {
                self.report.rejected.count(&e);
                return None;
            }
        };
        if packet.answers == 0 {
            self.report.hellos += 1;
            self.peer.get_or_insert(from);
            return None;
        }
        if packet.answers > self.last_state {
            self.report.bad_answers += 1;
            return None;
        }
        if let Some(last) = self.last_torque_seq {
            if packet.sequence == last {
                self.report.duplicates += 1;
                return None;
            }
            if packet.sequence < last {
                self.report.out_of_order += 1;
                return None;
            }
        }
        self.last_torque_seq = Some(packet.sequence);
        self.peer.get_or_insert(from);
        Some(packet.torque)
    }
}
