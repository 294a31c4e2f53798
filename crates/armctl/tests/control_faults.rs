//! Faults in the plant, each detected and survived (issue 10, item 3): the PUMA 560 (it has
//! brakes), every effect of the plant on, 20 % tachometer noise, following a 0.4 rad move of
//! its first three joints when the fault comes (at 300 ms). On each: the controller reaches a
//! safe state (holding, or asking for the brakes where holding fails), every command is finite
//! and within the torque limit, the fault is an event naming its cause, and once the fault is
//! gone `clear_fault` and a move home are accepted and the arm gets there.
//!
//! The sensor faults are made between `Plant::measure` and `Controller::update` (what the
//! wiring delivers), the drive and contact faults between the command and `Plant::step`: an
//! obstacle is a stiff, damped contact (1e4 N·m/rad, 200 N·m·s/rad) the test adds to the
//! joint's torque each period; an end stop is the plant's own (`PlantConfig::end_stops`).
//!
//! `cargo test -p armctl --test control_faults -- --nocapture` prints the table of
//! docs/faults.md (fault; detected after; state reached; what was lost).
#![allow(clippy::needless_range_loop)]

use armctl::arm::{ArmModel, Payload};
use armctl::control::{
    ControlState, Controller, ControllerConfig, Event, EventKind, FaultReason, JerkLimits,
};
use armctl::signals::Measurement;
use armctl::sim::{Plant, PlantConfig, PlantState};

const QP: [f64; 6] = [0.0, 0.5, -0.8, 0.0, 0.3, 0.0];
const INJECT: usize = 300;
/// The torque-rate limit every test runs with, N·m/s: 5 N·m a tick at 1 kHz, a full swing of
/// the PUMA's stall torques (97.6–186.4 N·m) in 40–75 ms. The plans are third order, their
/// jerk limits derived from it (`JerkLimits::FromTorqueRate`).
const RATE: f64 = 5000.0;
/// The slow drives' torque-rate limit, N·m/s (what some research arms accept): 1 N·m a tick;
/// see [`slow_drives_moves_home`].
const SLOW_RATE: f64 = 1000.0;

fn target() -> [f64; 6] {
    let mut q = QP;
    for j in 0..3 {
        q[j] += 0.4;
    }
    q
}

/// A stiff, damped contact keeping joint `j` below `wall` (rad): the torque it adds, N·m.
fn contact(s: &PlantState, j: usize, wall: f64, above: bool) -> f64 {
    let pen = if above {
        s.position[j] - wall
    } else {
        wall - s.position[j]
    };
    if pen <= 0.0 {
        return 0.0;
    }
    let sign = if above { -1.0 } else { 1.0 };
    let rate = if above { s.velocity[j] } else { -s.velocity[j] };
    sign * (1e4 * pen + 200.0 * rate.max(0.0))
}

struct Sim {
    plant: Plant,
    ctl: Controller,
    k: usize,
    events: Vec<Event>,
    tmax: Vec<f64>,
    /// Largest |command| / limit, and largest change of a command between ticks, N·m.
    worst_ratio: f64,
    worst_step: f64,
    last: [f64; 6],
    /// Whether the test applied the brakes because the controller asked.
    braked: bool,
    /// The torque-rate limit, N·m/s.
    rate: f64,
    /// Ticks on which some joint's command moved by the whole rate limit (it bound).
    rate_bound: usize,
}

impl Sim {
    fn new() -> Self {
        Self::with(|_| {})
    }

    /// The same with the controller's configuration changed by `change`.
    fn with(change: impl FnOnce(&mut ControllerConfig)) -> Self {
        Self::configured(ControllerConfig::paper(), RATE, change)
    }

    /// `base` with the 20 ms hover and the torque-rate limit `rate` (N·m/s), then `change`.
    fn configured(
        base: ControllerConfig,
        rate: f64,
        change: impl FnOnce(&mut ControllerConfig),
    ) -> Self {
        let arm = ArmModel::puma560();
        let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 5).unwrap();
        plant.reset(&QP, &[0.0; 6]).unwrap();
        let mut cfg = base;
        cfg.supervisor.replan_latency = 0.02;
        cfg.max_torque_rate = Some(vec![rate; 6]);
        change(&mut cfg);
        let mut ctl = Controller::new(arm, cfg).unwrap();
        let m = plant.measure();
        let tau0 = ctl.update(0.0, &m).unwrap();
        ctl.move_to(&target(), None).unwrap();
        plant.step(&tau0).unwrap();
        let tmax = ctl.max_torque().to_vec();
        let mut last = [0.0; 6];
        last.copy_from_slice(&tau0);
        Self {
            plant,
            ctl,
            k: 0,
            events: Vec::new(),
            tmax,
            worst_ratio: 0.0,
            worst_step: 0.0,
            last,
            braked: false,
            rate,
            rate_bound: 0,
        }
    }

    /// One period: `reading` may change the measurement (and its time) or skip the update
    /// (false: the plant runs on the last command); `world` adds torque to the drive's.
    fn tick(
        &mut self,
        reading: &mut dyn FnMut(usize, &mut Measurement, &mut f64) -> bool,
        world: &mut dyn FnMut(usize, &PlantState, &mut [f64; 6]),
    ) {
        self.k += 1;
        let mut t = self.plant.state().time;
        let mut m = self.plant.measure();
        let mut tau = [0.0; 6];
        if reading(self.k, &mut m, &mut t) {
            match self.ctl.update(t, &m) {
                Ok(u) => {
                    let limit = self.rate * self.ctl.dt();
                    self.rate_bound += (0..6)
                        .any(|j| (u[j] - self.last[j]).abs() >= limit * (1.0 - 1e-9))
                        as usize;
                    for j in 0..6 {
                        assert!(
                            u[j].is_finite(),
                            "tick {}: joint {j} command {}",
                            self.k,
                            u[j]
                        );
                        self.worst_ratio = self.worst_ratio.max(u[j].abs() / self.tmax[j]);
                        self.worst_step = self.worst_step.max((u[j] - self.last[j]).abs());
                    }
                    self.last.copy_from_slice(&u);
                }
                Err(e) => panic!("tick {}: update refused: {e}", self.k),
            }
        }
        tau.copy_from_slice(&self.last);
        world(self.k, self.plant.state(), &mut tau);
        if self.ctl.wants_brakes() && !self.braked {
            self.plant.set_brakes(true);
            self.braked = true;
        }
        self.plant.step(&tau).unwrap();
        self.ctl.take_events(&mut self.events);
    }

    fn run(
        &mut self,
        ticks: usize,
        reading: &mut dyn FnMut(usize, &mut Measurement, &mut f64) -> bool,
        world: &mut dyn FnMut(usize, &PlantState, &mut [f64; 6]),
    ) {
        for _ in 0..ticks {
            self.tick(reading, world);
        }
    }

    fn first_fault(&self) -> Option<(f64, FaultReason)> {
        self.events.iter().find_map(|e| {
            if let EventKind::Fault { reason } = e.kind {
                Some((e.time, reason))
            } else {
                None
            }
        })
    }

    fn first_alarm(&self) -> Option<f64> {
        self.events
            .iter()
            .find(|e| matches!(e.kind, EventKind::Alarm { .. }))
            .map(|e| e.time)
    }

    /// The fault gone: clear it, move home; the arm must get there (within 5 mrad).
    fn recover(&mut self) {
        if let Err(e) = self.try_home() {
            panic!("home: {e}");
        }
    }

    /// [`Sim::recover`], saying what went wrong instead of failing.
    fn try_home(&mut self) -> Result<(), String> {
        if self.braked {
            self.plant.set_brakes(false);
            self.braked = false;
        }
        self.ctl.clear_fault();
        if self.ctl.state() == ControlState::Fault {
            return Err("still in fault after clear_fault".into());
        }
        let from = self.events.len();
        self.ctl
            .move_to(&QP, None)
            .map_err(|e| format!("a move home after the fault refused: {e}"))?;
        self.run(5000, &mut |_, _, _| true, &mut |_, _, _| {});
        if self.ctl.state() != ControlState::Holding {
            let fault = self.events[from..].iter().find_map(|e| {
                if let EventKind::Fault { reason } = e.kind {
                    Some(reason.name())
                } else {
                    None
                }
            });
            return Err(format!(
                "{:?} ({})",
                self.ctl.state(),
                fault.unwrap_or("no fault")
            ));
        }
        let q = self.plant.state().position;
        for j in 0..6 {
            if (q[j] - QP[j]).abs() >= 5e-3 {
                return Err(format!("joint {j} at {} not home {}", q[j], QP[j]));
            }
        }
        Ok(())
    }

    fn report(&self, fault: &str, detected: Option<f64>, state: &str, lost: &str) {
        // from the first faulty tick (plant time (INJECT + 1) ms)
        let after = detected.map_or("none needed".to_string(), |t| {
            let after = t - (INJECT + 1) as f64 * 1e-3;
            if after >= 0.0 {
                format!("{:.0} ms", after * 1e3)
            } else {
                format!("(an alarm {:.0} ms before it)", -after * 1e3)
            }
        });
        // the cause: the first fault's variant and joint
        let cause = match self.first_fault() {
            Some((_, reason)) => {
                let name = format!("{reason:?}");
                let name = name.split([' ', '{', '(']).next().unwrap_or("").to_string();
                match reason.joint() {
                    Some(j) => format!("`{name}` (joint {j})"),
                    None => format!("`{name}`"),
                }
            }
            None => "—".to_string(),
        };
        eprintln!(
            "| {fault} | {after} | {cause} | {state} | {lost} | {:.2} | {:.1} |",
            self.worst_ratio, self.worst_step
        );
        assert!(
            self.worst_ratio <= 1.0 + 1e-12,
            "a command beyond its limit: {}",
            self.worst_ratio
        );
        let step = self.rate * self.ctl.dt();
        assert!(
            self.worst_step <= step * (1.0 + 1e-9),
            "a command step of {} N·m beyond the rate limit's {step} N·m",
            self.worst_step
        );
    }
}

fn good(_: usize, _: &mut Measurement, _: &mut f64) -> bool {
    true
}

/// A tachometer dropping out (NaN) for 20 ms. Catches a NaN passed to the servo, a fault that
/// does not fade out and ask for the brakes, a controller that cannot be restarted.
#[test]
fn velocity_sensor_drops_out() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.run(
        20,
        &mut |_, m, _| {
            m.velocity[1] = f64::NAN;
            true
        },
        &mut |_, _, _| {},
    );
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(
            reason,
            FaultReason::NonFiniteMeasurement {
                joint: 1,
                quantity: "velocity",
                ..
            }
        ),
        "{reason:?}"
    );
    assert!(
        s.braked,
        "the brakes were asked while the readings were lost"
    );
    s.run(100, &mut good, &mut |_, _, _| {});
    assert_eq!(s.ctl.state(), ControlState::Fault);
    s.report(
        "tachometer of joint 1 drops out (NaN, 20 ms)",
        Some(t),
        "fault: faded out, brakes asked while blind; then holding",
        "the move and the queue",
    );
    s.recover();
}

/// A tachometer frozen at its last value mid-move. Catches a frozen velocity taken as true
/// (the D term then fights the real motion) and a restart allowed while it is still frozen.
#[test]
fn velocity_sensor_freezes() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    let frozen = s.plant.measure().velocity[1];
    assert!(
        frozen.abs() > 0.05,
        "joint 1 moves at {frozen} rad/s when it freezes"
    );
    let mut freeze = move |_: usize, m: &mut Measurement, _: &mut f64| {
        m.velocity[1] = frozen;
        true
    };
    s.run(300, &mut freeze, &mut |_, _, _| {});
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(reason, FaultReason::TachometerDisagrees { joint: 1, .. }),
        "{reason:?}"
    );
    // frozen at its true cruise speed it cannot be told from the truth: it is found when the
    // joint's speed departs from it (the deceleration)
    assert!(
        t - (INJECT + 1) as f64 * 1e-3 <= 0.3,
        "detected after {} s",
        t
    );
    // still frozen: cleared, it faults again rather than move on a reading it cannot trust
    s.ctl.clear_fault();
    s.ctl.move_to(&QP, None).unwrap();
    s.events.clear();
    s.run(200, &mut freeze, &mut |_, _, _| {});
    assert!(
        matches!(
            s.first_fault(),
            Some((_, FaultReason::TachometerDisagrees { .. }))
        ),
        "{:?}",
        s.first_fault()
    );
    s.report(
        "tachometer of joint 1 freezes at its value mid-move",
        Some(t),
        "fault: holding; faults again if cleared while frozen",
        "the move and the queue",
    );
    s.recover();
}

/// A tachometer reading zero mid-move (its signal lost, not NaN).
#[test]
fn velocity_sensor_reads_zero() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.run(
        300,
        &mut |_, m, _| {
            m.velocity[0] = 0.0;
            true
        },
        &mut |_, _, _| {},
    );
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(reason, FaultReason::TachometerDisagrees { joint: 0, .. }),
        "{reason:?}"
    );
    s.report(
        "tachometer of joint 0 reads 0 while it turns",
        Some(t),
        "fault: holding",
        "the move and the queue",
    );
    s.recover();
}

/// An encoder glitch: one reading 50 mrad off. Catches the glitch fed to the servo (a full
/// torque kick) or to the supervisor (a replan from a false state).
#[test]
fn encoder_glitch() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.run(
        1,
        &mut |_, m, _| {
            m.position[2] += 0.05;
            true
        },
        &mut |_, _, _| {},
    );
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(reason, FaultReason::PositionJump { joint: 2, .. }),
        "{reason:?}"
    );
    s.run(100, &mut good, &mut |_, _, _| {});
    assert_eq!(s.ctl.state(), ControlState::Fault);
    assert!(!s.ctl.wants_brakes(), "holding works: no brakes");
    s.report(
        "encoder of joint 2 jumps 50 mrad for one reading",
        Some(t),
        "fault: the reading dropped, holding",
        "the move and the queue",
    );
    s.recover();
}

/// Joint 0 stalls on an obstacle in its path. Catches a controller that pushes on (an
/// integrator winding up against the obstacle) instead of giving up and holding.
#[test]
fn joint_stalls_on_an_obstacle() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    let wall = s.plant.state().position[0] + 0.02;
    let mut obstacle =
        move |_: usize, st: &PlantState, tau: &mut [f64; 6]| tau[0] += contact(st, 0, wall, true);
    s.run(1500, &mut good, &mut obstacle);
    let (t, reason) = s.first_fault().expect("a fault");
    // the stall detector, before the supervisor has eased the limits to its floor
    assert!(
        matches!(reason, FaultReason::Stalled { joint: 0, .. }),
        "{reason:?}"
    );
    let after = t - (INJECT + 1) as f64 * 1e-3;
    assert!(
        after < 0.25,
        "stalled found {after} s after the obstacle was placed"
    );
    let q0 = s.plant.state().position[0];
    assert!(q0 < wall + 0.01, "joint 0 at {q0}, the wall at {wall}");
    // holding where it stopped: it presses no harder than it had (not at the drive's limit)
    assert!(
        s.last[0].abs() < 0.9 * s.tmax[0],
        "still pushing {} N·m",
        s.last[0]
    );
    s.report(
        "joint 0 stalls on an obstacle 20 mrad ahead",
        Some(t),
        "fault: holding at the obstacle",
        "the move and the queue",
    );
    s.recover();
}

/// The stall detector off (`stall_ticks` 0), the same obstacle is found by the supervisor
/// only, after its replans (catches a detector that ignores its setting, and shows what it
/// buys: the time of the table's obstacle row against this one's).
#[test]
fn an_obstacle_without_the_stall_detector_is_found_by_the_supervisor_later() {
    let mut s = Sim::with(|c| c.stall_ticks = 0);
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    let wall = s.plant.state().position[0] + 0.02;
    let mut obstacle =
        move |_: usize, st: &PlantState, tau: &mut [f64; 6]| tau[0] += contact(st, 0, wall, true);
    s.run(1500, &mut good, &mut obstacle);
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(
            reason,
            FaultReason::TooManyReplans { joint: 0, .. } | FaultReason::AtFloor { joint: 0, .. }
        ),
        "{reason:?}"
    );
    let after = t - (INJECT + 1) as f64 * 1e-3;
    assert!(
        after > 0.5,
        "found {after} s after, as soon as the stall detector would"
    );
    s.report(
        "joint 0 stalls on an obstacle 20 mrad ahead, stall detector off",
        Some(t),
        "fault: holding at the obstacle",
        "the move and the queue",
    );
    s.recover();
}

/// A drive stuck at its current limit drives joint 0 into its end stop. Catches a controller
/// that holds on while the joint is carried away, never asking for the brakes.
#[test]
fn drive_stuck_at_its_limit_into_the_end_stop() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    let tmax = s.tmax[0];
    let stop = s.ctl.model().joints()[0].max_position;
    // the plant's own end stop holds the joint: no contact added here
    let mut stuck = move |_: usize, _: &PlantState, tau: &mut [f64; 6]| tau[0] = tmax;
    s.run(3000, &mut good, &mut stuck);
    let q0 = s.plant.state().position[0];
    assert!(
        q0 > stop && q0 < stop + 0.05,
        "joint 0 at {q0}: not resting in its end stop at {stop}"
    );
    assert!(
        s.plant.state().stop_torque[0] < 0.0,
        "the stop pushes back: {}",
        s.plant.state().stop_torque[0]
    );
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(
            reason,
            FaultReason::Stalled { joint: 0, .. }
                | FaultReason::TooManyReplans { joint: 0, .. }
                | FaultReason::AtFloor { joint: 0, .. }
                | FaultReason::ReplanFailed { .. }
        ),
        "{reason:?}"
    );
    assert_eq!(reason.joint(), Some(0), "{reason:?}");
    assert!(s.braked, "carried from the hold: the brakes were asked");
    s.report(
        "drive of joint 0 stuck at +stall torque, into its end stop",
        Some(t),
        "fault; carried off the hold: brakes asked (they cannot hold a stall-torque drive)",
        "the move, the queue and the position",
    );
    s.recover();
}

/// A 3 kg part picked up mid-move, unannounced: the paper's case.
#[test]
fn payload_picked_up_mid_move() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.plant
        .set_payload(Payload::from_components(
            3.0,
            [0.0, 0.0, 0.05],
            [2e-3, 2e-3, 1e-3, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    s.run(4000, &mut good, &mut |_, _, _| {});
    assert!(s.first_fault().is_none(), "{:?}", s.first_fault());
    assert_eq!(s.ctl.state(), ControlState::Holding);
    let q = s.plant.state().position;
    for j in 0..3 {
        assert!((q[j] - target()[j]).abs() < 5e-3, "joint {j} at {}", q[j]);
    }
    s.report(
        "3 kg picked up mid-move",
        s.first_alarm(),
        "arrived, holding (alarm and replan if any)",
        "nothing (time)",
    );
    s.recover();
}

/// The payload let go of mid-move.
#[test]
fn payload_dropped_mid_move() {
    let mut s = Sim::new();
    s.plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0, 0.0, 0.05],
            [2e-3, 2e-3, 1e-3, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.plant.drop_payload();
    s.run(4000, &mut good, &mut |_, _, _| {});
    assert!(s.first_fault().is_none(), "{:?}", s.first_fault());
    assert_eq!(s.ctl.state(), ControlState::Holding);
    s.report(
        "2 kg dropped mid-move",
        s.first_alarm(),
        "arrived, holding",
        "nothing",
    );
    s.recover();
}

/// The controller misses ticks: one update 50 ms late (the plant ran on the last command).
/// Catches a late tick taken as an ordinary one (the servo integrating one period's worth).
#[test]
fn late_update() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.run(49, &mut |_, _, _| false, &mut |_, _, _| {});
    s.run(1, &mut good, &mut |_, _, _| {});
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(reason, FaultReason::MissedTicks { .. }),
        "{reason:?}"
    );
    s.run(200, &mut good, &mut |_, _, _| {});
    assert_eq!(s.ctl.state(), ControlState::Fault);
    s.report(
        "update 50 ms late (49 ticks missed)",
        Some(t),
        "fault: holding",
        "the move and the queue",
    );
    s.recover();
}

/// Readings out of order: one older than the last.
#[test]
fn readings_out_of_order() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    s.run(
        1,
        &mut |_, m, _| {
            m.time -= 0.003;
            true
        },
        &mut |_, _, _| {},
    );
    let (t, reason) = s.first_fault().expect("a fault");
    assert!(
        matches!(reason, FaultReason::TimeNotAdvancing { .. }),
        "{reason:?}"
    );
    s.report(
        "a reading 3 ms older than the last",
        Some(t),
        "fault: faded out one tick, then holding",
        "the move and the queue",
    );
    s.recover();
}

/// Time going backwards at the update: refused, nothing changes, the move goes on.
#[test]
fn update_time_going_back() {
    let mut s = Sim::new();
    s.run(INJECT, &mut good, &mut |_, _, _| {});
    let t = s.plant.state().time;
    let before = s.ctl.state();
    let e = s.ctl.update(t - 0.01, &s.plant.measure()).unwrap_err();
    assert!(
        matches!(e, armctl::control::ControlError::TimeNotAdvancing { .. }),
        "{e:?}"
    );
    assert_eq!(s.ctl.state(), before);
    s.run(3000, &mut good, &mut |_, _, _| {});
    assert_eq!(s.ctl.state(), ControlState::Holding);
    assert!(s.first_fault().is_none());
    s.report(
        "update time 10 ms back",
        Some((INJECT + 1) as f64 * 1e-3),
        "refused (Err), the move goes on and arrives",
        "nothing",
    );
}

/// Slow drives: a torque-rate limit of 1000 N·m/s (1 N·m a tick). Five of the runs above,
/// each then moving home, under the default scheme and the paper's, planned third order (the
/// jerk limits derived from the rate) and second order. The default scheme in third order must
/// bring the arm home in every one with every command step within the limit; the others are
/// reported (docs/faults.md). Catches third-order plans not taken where the rate limit is
/// given, a replan or hover stepping the acceleration the drive cannot follow, and a rate
/// limit broken on the way.
#[test]
fn slow_drives_moves_home() {
    type Run = fn(&mut Sim);
    let scenarios: [(&str, Run); 5] = [
        ("no fault: the move out, then home", |s| {
            s.run(2000, &mut good, &mut |_, _, _| {})
        }),
        ("3 kg picked up mid-move", |s| {
            s.run(INJECT, &mut good, &mut |_, _, _| {});
            s.plant
                .set_payload(Payload::from_components(
                    3.0,
                    [0.0, 0.0, 0.05],
                    [2e-3, 2e-3, 1e-3, 0.0, 0.0, 0.0],
                ))
                .unwrap();
            s.run(4000, &mut good, &mut |_, _, _| {});
        }),
        ("joint 0 stalls on an obstacle 20 mrad ahead", |s| {
            s.run(INJECT, &mut good, &mut |_, _, _| {});
            let wall = s.plant.state().position[0] + 0.02;
            let mut obstacle = move |_: usize, st: &PlantState, tau: &mut [f64; 6]| {
                tau[0] += contact(st, 0, wall, true)
            };
            s.run(1500, &mut good, &mut obstacle);
        }),
        ("update 50 ms late (49 ticks missed)", |s| {
            s.run(INJECT, &mut good, &mut |_, _, _| {});
            s.run(49, &mut |_, _, _| false, &mut |_, _, _| {});
            s.run(300, &mut good, &mut |_, _, _| {});
        }),
        ("tachometer of joint 0 reads 0 while it turns", |s| {
            s.run(INJECT, &mut good, &mut |_, _, _| {});
            s.run(
                100,
                &mut |_, m, _| {
                    m.velocity[0] = 0.0;
                    true
                },
                &mut |_, _, _| {},
            );
            s.run(200, &mut good, &mut |_, _, _| {});
        }),
    ];
    let configs: [(&str, fn() -> ControllerConfig, bool); 4] = [
        ("default, third order", ControllerConfig::model, true),
        ("default, second order", ControllerConfig::model, false),
        ("paper, third order", ControllerConfig::paper, true),
        ("paper, second order", ControllerConfig::paper, false),
    ];
    eprintln!(
        "| run at {SLOW_RATE} N·m/s | {} |",
        configs.map(|c| c.0).join(" | ")
    );
    let mut failures = Vec::new();
    for (name, scenario) in scenarios {
        let mut cells = Vec::new();
        for (config, base, third) in configs {
            let mut s = Sim::configured(base(), SLOW_RATE, |c| {
                if !third {
                    c.jerk = JerkLimits::SecondOrder;
                }
            });
            assert_eq!(s.ctl.third_order(), third);
            scenario(&mut s);
            let home = s.try_home();
            let alarms = s
                .events
                .iter()
                .filter(|e| matches!(e.kind, EventKind::Alarm { .. }))
                .count();
            let step_ok = s.worst_step <= SLOW_RATE * s.ctl.dt() * (1.0 + 1e-9);
            cells.push(match &home {
                Ok(()) => format!(
                    "home; {alarms} alarms, the rate limit bound {} ticks",
                    s.rate_bound
                ),
                Err(e) => format!("not home: {e}; {alarms} alarms"),
            });
            if third && config.starts_with("default") && (home.is_err() || !step_ok) {
                failures.push(format!(
                    "{name}: {:?}, largest step {} N·m",
                    home, s.worst_step
                ));
            }
        }
        eprintln!("| {name} | {} |", cells.join(" | "));
    }
    assert!(
        failures.is_empty(),
        "the default scheme in third order at {SLOW_RATE} N·m/s: {failures:?}"
    );
}
