//! The real-time loop: the controller run against a [`Robot`] at its period by absolute
//! deadlines, with each tick's wake-up latency and compute time recorded.
//!
//! Each tick sleeps until its deadline (`start + k·dt` on the monotonic clock: `clock_nanosleep`
//! with `TIMER_ABSTIME` on Linux, so that lateness never accumulates), reads the robot, runs
//! [`Controller::update`] at the deadline's time (a period added per deadline, `k` of them, as
//! the plant adds its own), asks the moves that are due, and writes
//! the torques. Where the system allows it the loop first raises the calling thread to
//! `SCHED_FIFO`, locks the process's memory (`mlockall`), pins the thread to one CPU and bounds
//! how long a CPU may take to wake from idle (`/dev/cpu_dma_latency`, the kernel's PM QoS; on an
//! idle machine, and in a virtual machine above all, leaving a deep idle state is most of a
//! wake-up's latency) — each only when asked, each reported as granted or refused with the
//! system's reason ([`RtSetup`]), and undone when the loop returns.
//!
//! **A missed deadline** — one whose tick could not start before the deadline after it — is not
//! caught up in a burst: the loop skips the deadlines it has passed (the last of them run at
//! once, late), tells the robot how many periods went
//! by without a command ([`Robot::missed`]: a real robot keeps applying the last command, the
//! simulated plant is advanced with it), and the controller sees the gap in its time. A gap
//! longer than a period plus the controller's `stale_after` while a move is followed faults the
//! controller ([`FaultReason::MissedTicks`](crate::control::FaultReason::MissedTicks)): the
//! arm is held rather than driven on a plan the loop has fallen behind. Every miss is counted in
//! the [`RtReport`].
//!
//! With no deadline missed, a run on the built-in plant is the run [`experiment::run_with`]
//! makes, bit for bit: the loop changes when ticks happen, never what they compute.
//!
//! The loop's body allocates nothing: the timing record and the event store are sized before
//! the first tick.
//!
//! [`experiment::run_with`]: crate::experiment::run_with

use crate::control::{ControlError, ControlState, Controller, Event, EVENT_CAPACITY};
use crate::experiment::Move;
use crate::signals::Robot;
use crate::MAX_DOF;

mod clock;
mod setup;

pub use setup::Grant;

/// How the real-time loop runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RtOptions {
    /// Longest run, s of controller time.
    pub max_duration: f64,
    /// Once every move has been asked and the controller holds (or is in fault), run this much
    /// longer, s, then stop; `None`: the full `max_duration`.
    pub settle: Option<f64>,
    /// `SCHED_FIFO` priority for the loop's thread (1–99); `None`: the thread's own scheduling.
    pub priority: Option<i32>,
    /// Lock the process's memory (`mlockall`, current and future pages) so that no page fault
    /// delays a tick.
    pub lock_memory: bool,
    /// Pin the loop's thread to this CPU.
    pub cpu: Option<usize>,
    /// Keep every CPU out of idle states that take longer than this to leave, µs, for the run
    /// (writes it to `/dev/cpu_dma_latency` and holds the file open; root or write access to that
    /// device needed). `Some(0)`: the CPUs poll rather than sleep, as `cyclictest` asks by
    /// default — less latency for more power.
    pub wake_latency_us: Option<u32>,
    /// Most events the report keeps (the rest are counted in [`RtReport::events_dropped`]).
    pub keep_events: usize,
}

impl Default for RtOptions {
    /// 30 s at most, 0.3 s of settling, no priority, memory locking, pinning or wake-up bound
    /// asked.
    fn default() -> Self {
        Self {
            max_duration: 30.0,
            settle: Some(0.3),
            priority: None,
            lock_memory: false,
            cpu: None,
            wake_latency_us: None,
            keep_events: 4096,
        }
    }
}

/// What the system granted of what [`RtOptions`] asked.
#[derive(Debug, Clone, PartialEq)]
pub struct RtSetup {
    /// `SCHED_FIFO` at the asked priority.
    pub priority: Grant,
    /// `mlockall`.
    pub lock_memory: Grant,
    /// Pinning to the asked CPU.
    pub cpu: Grant,
    /// The CPU wake-up latency bound (`/dev/cpu_dma_latency`).
    pub wake_latency: Grant,
}

/// One tick's timing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickTiming {
    /// Its deadline's index (`k`: the deadline is `start + k·dt`); skipped deadlines leave gaps.
    pub deadline: u64,
    /// How late the thread woke after the deadline, s (≥ 0 but for the clock's resolution).
    pub latency: f64,
    /// From waking to the torques written: read, update, write, s.
    pub compute: f64,
}

/// Order statistics of a set of durations, s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Spread {
    /// Median, s.
    pub median: f64,
    /// 99th percentile, s.
    pub p99: f64,
    /// 99.9th percentile, s.
    pub p999: f64,
    /// Largest, s.
    pub max: f64,
}

impl Spread {
    /// The statistics of `values` (s); zeros for none. The p-th percentile is the value at rank
    /// ⌈p·n⌉ (1-based) of the sorted values.
    pub fn of(values: impl Iterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.collect();
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        let at = |p: f64| v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        Self {
            median: at(0.5),
            p99: at(0.99),
            p999: at(0.999),
            max: v[v.len() - 1],
        }
    }
}

/// What a real-time run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RtReport {
    /// What the system granted.
    pub setup: RtSetup,
    /// The period, s.
    pub period: f64,
    /// Every tick run, in order.
    pub timings: Vec<TickTiming>,
    /// Deadlines skipped: a tick ended after the deadline beyond the next.
    pub missed_deadlines: u64,
    /// Ticks after which deadlines were skipped.
    pub late_ticks: u64,
    /// The longest gap the controller saw between two ticks, s (one period when none was
    /// missed).
    pub longest_gap: f64,
    /// The controller's events, in order (at most [`RtOptions::keep_events`]).
    pub events: Vec<Event>,
    /// Events past that many, not kept.
    pub events_dropped: u64,
    /// The moves the controller refused when they were due: the move's index in the list
    /// given, the time, the refusal (the run went on).
    pub refused_moves: Vec<(usize, f64, ControlError)>,
    /// The controller's state at the end.
    pub final_state: ControlState,
}

impl RtReport {
    /// The wake-up latencies' statistics.
    pub fn latency(&self) -> Spread {
        Spread::of(self.timings.iter().map(|t| t.latency))
    }
    /// The compute times' statistics.
    pub fn compute(&self) -> Spread {
        Spread::of(self.timings.iter().map(|t| t.compute))
    }
}

/// Why a real-time run stopped short.
#[derive(Debug, thiserror::Error)]
pub enum RtError {
    /// The robot and the controller disagree on the joint count.
    #[error("the robot has {robot} joints, the controller {controller}")]
    Mismatch {
        /// The robot's.
        robot: usize,
        /// The controller's.
        controller: usize,
    },
    /// A move's time is not finite and non-negative.
    #[error("move {index}: time {at} s is not finite and non-negative")]
    MoveTime {
        /// Its index.
        index: usize,
        /// Its time, s.
        at: f64,
    },
    /// The robot failed (read, write, or the periods it was told it missed), at controller time
    /// `time`.
    #[error("at {time} s: the robot: {reason}")]
    Robot {
        /// Controller time, s.
        time: f64,
        /// Its error, in words.
        reason: String,
    },
    /// The controller refused a tick.
    #[error("at {time} s: {error}")]
    Control {
        /// Controller time, s.
        time: f64,
        /// Its refusal.
        error: ControlError,
    },
    /// The hook run between ticks stopped the run.
    #[error("at {time} s: {reason}")]
    Hook {
        /// Controller time, s.
        time: f64,
        /// Why.
        reason: String,
    },
    /// The loop fell so far behind that it stopped: more periods passed in one gap than a robot
    /// is told of at once.
    #[error("at {time} s: {periods} periods went by in one tick; the loop stopped")]
    TooFarBehind {
        /// Controller time, s.
        time: f64,
        /// Periods missed.
        periods: u64,
    },
}

/// Most periods one gap may skip before the loop gives up (10 s at 1 kHz).
pub const MAX_SKIPPED_PERIODS: u64 = 10_000;

/// Run `controller` against `robot` in real time at the controller's period, asking `moves` at
/// their times (s of controller time; one the controller refuses is kept in
/// [`RtReport::refused_moves`] and the run goes on), until [`RtOptions`] says to stop. `between` runs at the
/// start of each tick with the tick's time, before the robot is read (plant changes of a
/// scenario, a test's injected delay); its `Err` stops the run.
///
/// The calling thread's scheduling is changed as `options` asks for the run and restored
/// afterwards.
pub fn run_rt<R: Robot>(
    robot: &mut R,
    controller: &mut Controller,
    moves: &[Move],
    options: &RtOptions,
    mut between: impl FnMut(&mut R, f64) -> Result<(), String>,
) -> Result<RtReport, RtError> {
    let n = controller.dof();
    if robot.dof() != n {
        return Err(RtError::Mismatch {
            robot: robot.dof(),
            controller: n,
        });
    }
    for (index, m) in moves.iter().enumerate() {
        if !m.at.is_finite() || m.at < 0.0 {
            return Err(RtError::MoveTime { index, at: m.at });
        }
    }
    let mut order: Vec<usize> = (0..moves.len()).collect();
    order.sort_by(|&a, &b| moves[a].at.total_cmp(&moves[b].at));
    let dt = controller.dt();
    let steps = (options.max_duration / dt).ceil().max(0.0) as u64;
    let mut report = RtReport {
        setup: RtSetup {
            priority: Grant::NotAsked,
            lock_memory: Grant::NotAsked,
            cpu: Grant::NotAsked,
            wake_latency: Grant::NotAsked,
        },
        period: dt,
        timings: Vec::with_capacity(steps.min(100_000_000) as usize),
        missed_deadlines: 0,
        late_ticks: 0,
        longest_gap: 0.0,
        events: Vec::with_capacity(options.keep_events),
        events_dropped: 0,
        refused_moves: Vec::with_capacity(moves.len()),
        final_state: controller.state(),
    };
    let mut scratch: Vec<Event> = Vec::with_capacity(EVENT_CAPACITY);
    let guard = setup::apply(
        options.priority,
        options.lock_memory,
        options.cpu,
        options.wake_latency_us,
    );
    report.setup = guard.granted();
    let result = ticks(
        robot,
        controller,
        moves,
        &order,
        options,
        steps,
        &mut between,
        &mut report,
        &mut scratch,
    );
    drop(guard);
    report.final_state = controller.state();
    result.map(|()| report)
}

#[allow(clippy::too_many_arguments)]
fn ticks<R: Robot>(
    robot: &mut R,
    controller: &mut Controller,
    moves: &[Move],
    order: &[usize],
    options: &RtOptions,
    steps: u64,
    between: &mut impl FnMut(&mut R, f64) -> Result<(), String>,
    report: &mut RtReport,
    scratch: &mut Vec<Event>,
) -> Result<(), RtError> {
    let n = controller.dof();
    let dt = controller.dt();
    let period = clock::Nanos::from_seconds(dt);
    // the first deadline a period ahead, so that the setup's own cost does not make it late
    let start = clock::now().after(period);
    let mut k: u64 = 0;
    // the controller's time: a period added per deadline (run or skipped), as the plant keeps
    // its own, so that a reading's time and the tick's agree to the bit
    let mut t = 0.0;
    let mut last_t: Option<f64> = None;
    let mut next = 0;
    let mut settled_since: Option<f64> = None;
    let mut torque = [0.0; MAX_DOF];
    for _ in 0..steps {
        let deadline = start.after(period.times(k));
        clock::sleep_until(deadline);
        let woke = clock::now();
        if let Some(last) = last_t {
            report.longest_gap = report.longest_gap.max(t - last);
        }
        last_t = Some(t);
        between(robot, t).map_err(|reason| RtError::Hook { time: t, reason })?;
        let m = robot.read().map_err(|e| RtError::Robot {
            time: t,
            reason: e.to_string(),
        })?;
        let tau = controller
            .update(t, &m)
            .map_err(|error| RtError::Control { time: t, error })?;
        while next < order.len() && moves[order[next]].at <= t + 0.5 * dt {
            let mv = &moves[order[next]];
            // a move the controller refuses (in fault, out of reach) is the program's to hear
            // of, not the loop's to stop for: the arm goes on being held
            if let Err(error) = controller.move_to(&mv.position, mv.velocity.as_deref()) {
                if report.refused_moves.len() < report.refused_moves.capacity() {
                    report.refused_moves.push((order[next], t, error));
                }
            }
            next += 1;
        }
        torque[..n].copy_from_slice(tau.as_slice());
        robot.write(&torque[..n]).map_err(|e| RtError::Robot {
            time: t,
            reason: e.to_string(),
        })?;
        let done = clock::now();
        report.timings.push(TickTiming {
            deadline: k,
            latency: woke.seconds_since(deadline),
            compute: done.seconds_since(woke),
        });
        scratch.clear();
        controller.take_events(scratch);
        for e in scratch.iter() {
            if report.events.len() < options.keep_events {
                report.events.push(*e);
            } else {
                report.events_dropped += 1;
            }
        }
        if let Some(settle) = options.settle {
            let idle = next == order.len()
                && controller.queued() == 0
                && matches!(
                    controller.state(),
                    ControlState::Holding | ControlState::Fault | ControlState::Idle
                );
            if idle {
                let since = *settled_since.get_or_insert(t);
                if t - since >= settle {
                    break;
                }
            } else {
                settled_since = None;
            }
        }
        k += 1;
        t += dt;
        // A tick that ended after the next deadline runs that one at once, late; one that ended
        // after the deadline beyond it skips the deadlines it passed, the last of them run at
        // once: no tick runs more than a period late, and none are caught up in a burst.
        let behind = done.periods_past(start.after(period.times(k + 1)), period);
        if behind > 0 {
            if behind > MAX_SKIPPED_PERIODS {
                return Err(RtError::TooFarBehind {
                    time: t,
                    periods: behind,
                });
            }
            report.missed_deadlines += behind;
            report.late_ticks += 1;
            robot
                .missed(behind as u32, &torque[..n])
                .map_err(|e| RtError::Robot {
                    time: t,
                    reason: e.to_string(),
                })?;
            k += behind;
            for _ in 0..behind {
                t += dt;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_the_ranks_they_name() {
        // catches: an off-by-one rank (the 99th of 1000 values is the 990th), an unsorted input
        let values: Vec<f64> = (1..=1000).rev().map(f64::from).collect();
        let s = Spread::of(values.into_iter());
        assert_eq!(
            (s.median, s.p99, s.p999, s.max),
            (500.0, 990.0, 999.0, 1000.0)
        );
        assert_eq!(Spread::of(std::iter::empty()), Spread::default());
        assert_eq!(Spread::of([3.0].into_iter()).p999, 3.0);
    }
}
