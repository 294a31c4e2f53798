//! Controllers side by side on one scenario: the machinery of the controller benchmark
//! (`benches/controllers.rs`), the payload tests and `armctl sweep`.
//!
//! A [`Scenario`] is an arm, a start pose, a list of moves (chained through their final
//! velocities), a payload the controllers are not told of, a medium, sensor noise and a seed.
//! [`Scenario::oracle`] finds the nominal plans (what the paper's controller plans, knowing
//! nothing of the payload), and how much they must be slowed down for the true arm to follow
//! them ([`oracle_time_scale`](super::oracle::oracle_time_scale)); [`Scenario::run`] runs one
//! [`Contender`] from the identical plant state (a plant snapshot taken once) and judges the
//! run on the plant's true state ([`evaluate`](super::metrics::evaluate)).
//!
//! Every run is a pure function of its scenario and contender: the same inputs give the same
//! outcome, bit for bit, whichever thread runs them.

use super::metrics::{evaluate, Outcome, Tolerance};
use super::oracle::{critical_payload, is_feasible, oracle_time_scale};
use super::{run, run_plain, ExperimentError, Move, RunOptions};
use crate::arm::{ArmModel, Payload};
use crate::control::baseline::{ComputedTorque, StepPid};
use crate::control::limits::{tuned_bandwidth, tuned_gains};
use crate::control::{AlarmAction, Controller, ControllerConfig, JointController, JointGains};
use crate::plan::DynTrajectory;
use crate::signals::Measurement;
use crate::sim::{Plant, PlantConfig, PlantSnapshot, SensorSide, WaterTank};
use nalgebra::{Matrix3, Vector3};

/// The controllers the benchmark compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Contender {
    /// (a) The servo alone, its reference stepped to the final target: PID to a step, no plan.
    StepPid,
    /// (b) The servo on the fixed nominal plan: the supervisor off.
    FixedPlan,
    /// (c) The common industrial trajectory controller: abort and hold the measured position
    /// when a joint's path error exceeds 0.2 rad.
    AbortAndHold,
    /// (d) Computed torque with the exact model, payload and medium, on the nominal plan slowed
    /// to the oracle's time scale: the oracle, not realisable without a-priori knowledge.
    ComputedTorque,
    /// (e) The paper's adaptive scheme at its defaults.
    Adaptive,
    /// (f) (e) with gravity feed-forward from the nominal model.
    AdaptiveGravity,
}

impl Contender {
    /// All six, in the benchmark's order.
    pub const ALL: [Contender; 6] = [
        Contender::StepPid,
        Contender::FixedPlan,
        Contender::AbortAndHold,
        Contender::ComputedTorque,
        Contender::Adaptive,
        Contender::AdaptiveGravity,
    ];

    /// A short name for tables: "a step PID", "b PID on the fixed plan", ….
    pub fn name(&self) -> &'static str {
        match self {
            Contender::StepPid => "a step PID",
            Contender::FixedPlan => "b PID on the fixed plan",
            Contender::AbortAndHold => "c abort and hold",
            Contender::ComputedTorque => "d computed torque",
            Contender::Adaptive => "e adaptive",
            Contender::AdaptiveGravity => "f adaptive + gravity ff",
        }
    }
}

/// One scenario of the benchmark.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The arm (the controllers' nominal model: no payload).
    pub arm: ArmModel,
    /// Where it starts, at rest, rad.
    pub start: Vec<f64>,
    /// The moves, all asked at the start, chained.
    pub moves: Vec<Move>,
    /// The payload the plant carries and no controller is told of.
    pub payload: Payload,
    /// The plant's configuration (medium, sensors, effects).
    pub plant: PlantConfig,
    /// The seed of the sensor noise.
    pub seed: u64,
}

/// What the oracle says of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Oracle {
    /// The nominal plans, one per move, as the controller checks them.
    pub plans: Vec<DynTrajectory>,
    /// The smallest uniform slow-down that makes every plan feasible for the true arm.
    pub time_scale: f64,
    /// `time_scale` times the plans' total duration, s.
    pub time: f64,
}

/// A payload of `mass` kg at the flange's origin shaped like a small solid (inertia 4e-4 kg·m²
/// per kg about each axis): the benchmark's unit of load.
pub fn point_payload(mass: f64) -> Payload {
    Payload { mass, com: Vector3::zeros(), inertia: Matrix3::identity() * 4e-4 * mass }
}

/// The whole arm in water: drag light enough that the nominal plans of the paper's arm stay
/// feasible without a payload (a heavier tank makes them infeasible by itself, and λ = m/m_crit
/// means nothing), heavy enough to take a good part of their margin (m_crit falls by a third to
/// a half).
pub fn water_tank() -> WaterTank {
    WaterTank { min: [-2.0, -2.0, -2.0], max: [2.0, 2.0, 2.0], linear_drag: 0.5, quadratic_drag: 1.0 }
}

/// The nominal plans of `moves` from `start` at rest: what a controller knowing nothing of the
/// load plans, checked as it checks them.
pub fn nominal_plans(arm: &ArmModel, start: &[f64], moves: &[Move]) -> Result<Vec<DynTrajectory>, ExperimentError> {
    let mut c = Controller::new(arm.clone(), ControllerConfig::default())?;
    let zero = vec![0.0; start.len()];
    let m = Measurement::new(0.0, start, &zero).map_err(|e| ExperimentError::Move { index: 0, reason: e.to_string() })?;
    c.update(0.0, &m)?;
    moves.iter().map(|mv| Ok(c.move_to(&mv.position, mv.velocity.as_deref())?.trajectory)).collect()
}

/// `m_crit` of `plans` in `config`'s medium: the lightest [`point_payload`] that makes one of
/// them infeasible for `arm` (kg; `None` when not even 100 kg does).
pub fn critical_mass(arm: &ArmModel, config: &PlantConfig, plans: &[DynTrajectory]) -> Option<f64> {
    plans.iter().filter_map(|p| critical_payload(arm, config, p, &point_payload(1.0), 100.0, config.dt)).reduce(f64::min)
}

/// A small deterministic generator (splitmix64), so that the benchmark's moves depend on no
/// crate's version.
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next number, uniform in [0, 1).
    pub fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The benchmark's move sets for `arm` from `start`: for each entry of `legs`, that many moves
/// of joints 0–2 chained (each joint 5–15° per leg in a direction drawn once per set, the
/// intermediate targets passed at a third of the velocity limit), drawn from `seed`. The
/// shoulder (joint 1) always lifts, and a set is kept only if the arm can still hold 3.5 times
/// its m_crit still along its whole path, in air: λ = 2.5 must stay within what the true arm
/// can do at all, for any controller (a lowering move's m_crit is about as heavy as the arm can
/// hold).
pub fn standard_move_sets(arm: &ArmModel, start: &[f64], legs: &[usize], seed: u64) -> Result<Vec<Vec<Move>>, ExperimentError> {
    let probe = Controller::new(arm.clone(), ControllerConfig::default())?;
    let vmax = probe.max_velocity().to_vec();
    let air = PlantConfig::default();
    let mut r = SplitMix(seed);
    let mut sets = Vec::new();
    for &n in legs {
        for _attempt in 0..1000 {
            let sign: Vec<f64> = (0..3).map(|j| if j != 1 && r.next_unit() < 0.5 { -1.0 } else { 1.0 }).collect();
            let mut p = start.to_vec();
            let mut set = Vec::new();
            for leg in 0..n {
                for j in 0..3 {
                    p[j] += sign[j] * (5.0 + 10.0 * r.next_unit()).to_radians();
                }
                let last = leg + 1 == n;
                let v: Vec<f64> = (0..p.len()).map(|j| if j < 3 && !last { sign[j] * vmax[j] / 3.0 } else { 0.0 }).collect();
                set.push(Move { at: 0.0, position: p.clone(), velocity: (!last).then_some(v) });
            }
            let plans = nominal_plans(arm, start, &set)?;
            let Some(mcrit) = critical_mass(arm, &air, &plans) else { continue };
            let mut heavy = arm.clone();
            heavy.set_payload(point_payload(3.5 * mcrit))?;
            if plans.iter().all(|p| is_feasible(&heavy, &air, p, 1000.0, 1e-2)) {
                sets.push(set);
                break;
            }
        }
    }
    Ok(sets)
}

impl Scenario {
    fn true_arm(&self) -> Result<ArmModel, ExperimentError> {
        let mut a = self.arm.clone();
        a.set_payload(self.payload)?;
        Ok(a)
    }

    /// The final target of the moves, rad.
    pub fn target(&self) -> &[f64] {
        self.moves.last().map_or(&self.start[..], |m| &m.position[..])
    }

    /// The nominal plans and the oracle's time; `None` when the true arm cannot follow them at
    /// any speed (it cannot hold the load).
    pub fn oracle(&self) -> Result<Option<Oracle>, ExperimentError> {
        let plans = nominal_plans(&self.arm, &self.start, &self.moves)?;
        let true_arm = self.true_arm()?;
        let mut k: f64 = 1.0;
        for p in &plans {
            match oracle_time_scale(&true_arm, &self.plant, p, self.plant.dt) {
                Some(kp) => k = k.max(kp),
                None => return Ok(None),
            }
        }
        let total: f64 = plans.iter().map(|p| p.duration()).sum();
        Ok(Some(Oracle { plans, time_scale: k, time: k * total }))
    }

    /// The plant at the scenario's start, loaded, and its snapshot.
    pub fn plant(&self) -> Result<(Plant, PlantSnapshot), ExperimentError> {
        let mut p = Plant::new(self.arm.clone(), self.plant, self.seed)?;
        p.reset(&self.start, &vec![0.0; self.start.len()])?;
        p.set_payload(self.payload)?;
        let s = p.snapshot();
        Ok((p, s))
    }

    /// Run `contender` for `horizon` s from the plant state `start` (restored into `plant`),
    /// and judge it against the final target on the sensed side.
    pub fn run(&self, contender: Contender, oracle: &Oracle, plant: &mut Plant, start: &PlantSnapshot, horizon: f64) -> Result<(Outcome, super::Run), ExperimentError> {
        plant.restore(start)?;
        let arm = &self.arm;
        let dt = self.plant.dt;
        let r = match contender {
            Contender::StepPid => {
                let n = arm.dof();
                let mut g = vec![JointGains { proportional: 0.0, integral: 0.0, derivative: 0.0 }; n];
                tuned_gains(arm, &mut g)?;
                let tmax: Vec<f64> = arm.joints().iter().map(|j| j.drive.max_torque()).collect();
                let w0: Vec<f64> = arm.joints().iter().map(|j| j.drive.no_load_speed).collect();
                let mut s = StepPid::new(dt, &g, &tmax, &w0, Default::default(), self.target())?;
                run_plain(plant, &mut s as &mut dyn JointController, horizon)?
            }
            Contender::ComputedTorque => {
                let true_arm = self.true_arm()?;
                let tmax: Vec<f64> = arm.joints().iter().map(|j| j.drive.max_torque()).collect();
                let mut ct = ComputedTorque::new(true_arm.clone(), true, oracle.plans.clone(), oracle.time_scale, tuned_bandwidth(&arm.name), &tmax, dt)?;
                if let Some(tank) = plant.medium().copied() {
                    ct = ct.with_environment(std::sync::Arc::new(move |q: &[f64], qd: &[f64], out: &mut [f64]| {
                        // finite inputs: the kinematics cannot fail
                        let _ = tank.drag_efforts(&true_arm, q, qd, out);
                    }));
                }
                run_plain(plant, &mut ct, horizon)?
            }
            _ => {
                let mut cfg = ControllerConfig { dt, ..ControllerConfig::default() };
                match contender {
                    Contender::FixedPlan => cfg.supervisor.enabled = false,
                    Contender::AbortAndHold => {
                        cfg.supervisor.action = AlarmAction::AbortAndHold;
                        cfg.alarm_error = Some(vec![0.2; arm.dof()]);
                        cfg.saturation_ticks = 0;
                    }
                    Contender::AdaptiveGravity => cfg.servo.feedforward.gravity = true,
                    _ => {}
                }
                let mut ctl = Controller::new(arm.clone(), cfg)?;
                run(plant, &mut ctl, &self.moves, &RunOptions { max_duration: horizon, settle: None })?
            }
        };
        let side: SensorSide = self.plant.sensors.side;
        Ok((evaluate(&r, &self.start, self.target(), side, &Tolerance::default()), r))
    }
}
