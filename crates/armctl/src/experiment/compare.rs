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
use crate::plan::AnyDofTrajectory;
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
    /// (g) (e) with the paper's no-overspeeding rule on its replans
    /// ([`SupervisorOptions::forbid_overspeed`](crate::control::supervisor::SupervisorOptions)).
    AdaptiveNoOverspeed,
}

impl Contender {
    /// All seven, in the benchmark's order.
    pub const ALL: [Contender; 7] = [
        Contender::StepPid,
        Contender::FixedPlan,
        Contender::AbortAndHold,
        Contender::ComputedTorque,
        Contender::Adaptive,
        Contender::AdaptiveGravity,
        Contender::AdaptiveNoOverspeed,
    ];

    /// The contender a code names: its letter a–g, or step, fixed, abort, oracle (or
    /// computed-torque), adaptive, adaptive-gravity, no-overspeed.
    pub fn from_code(code: &str) -> Option<Contender> {
        Some(match code.trim() {
            "a" | "step" => Contender::StepPid,
            "b" | "fixed" => Contender::FixedPlan,
            "c" | "abort" => Contender::AbortAndHold,
            "d" | "oracle" | "computed-torque" => Contender::ComputedTorque,
            "e" | "adaptive" => Contender::Adaptive,
            "f" | "adaptive-gravity" => Contender::AdaptiveGravity,
            "g" | "no-overspeed" => Contender::AdaptiveNoOverspeed,
            _ => return None,
        })
    }

    /// A short name for tables: "a step PID", "b PID on the fixed plan", ….
    pub fn name(&self) -> &'static str {
        match self {
            Contender::StepPid => "a step PID",
            Contender::FixedPlan => "b PID on the fixed plan",
            Contender::AbortAndHold => "c abort and hold",
            Contender::ComputedTorque => "d computed torque",
            Contender::Adaptive => "e adaptive",
            Contender::AdaptiveGravity => "f adaptive + gravity ff",
            Contender::AdaptiveNoOverspeed => "g adaptive, no overspeeding",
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
    pub plans: Vec<AnyDofTrajectory>,
    /// The smallest uniform slow-down that makes every plan feasible for the true arm.
    pub time_scale: f64,
    /// `time_scale` times the plans' total duration, s.
    pub time: f64,
}

/// A payload of `mass` kg at the flange's origin shaped like a small solid (inertia 4e-4 kg·m²
/// per kg about each axis): the benchmark's unit of load.
pub fn point_payload(mass: f64) -> Payload {
    Payload {
        mass,
        com: Vector3::zeros(),
        inertia: Matrix3::identity() * 4e-4 * mass,
    }
}

/// The whole arm in water: drag light enough that the nominal plans of the paper's arm stay
/// feasible without a payload (a heavier tank makes them infeasible by itself, and λ = m/m_crit
/// means nothing), heavy enough to take a good part of their margin (m_crit falls by a third to
/// a half).
pub fn water_tank() -> WaterTank {
    WaterTank {
        min: [-2.0, -2.0, -2.0],
        max: [2.0, 2.0, 2.0],
        linear_drag: 0.5,
        quadratic_drag: 1.0,
    }
}

/// The nominal plans of `moves` from `start` at rest: what a controller knowing nothing of the
/// load plans, checked as it checks them.
pub fn nominal_plans(
    arm: &ArmModel,
    start: &[f64],
    moves: &[Move],
) -> Result<Vec<AnyDofTrajectory>, ExperimentError> {
    let mut c = Controller::new(arm.clone(), ControllerConfig::paper())?;
    let zero = vec![0.0; start.len()];
    let m = Measurement::new(0.0, start, &zero).map_err(|e| ExperimentError::Move {
        index: 0,
        reason: e.to_string(),
    })?;
    c.update(0.0, &m)?;
    // the paper's configuration plans second order
    (moves.iter().enumerate())
        .map(|(index, mv)| {
            c.move_to(&mv.position, mv.velocity.as_deref())?
                .trajectory
                .second()
                .copied()
                .ok_or(ExperimentError::Move {
                    index,
                    reason: "not a second-order plan".into(),
                })
        })
        .collect()
}

/// `m_crit` of `plans` in `config`'s medium: the lightest [`point_payload`] that makes one of
/// them infeasible for `arm` (kg; `None` when not even 100 kg does).
pub fn critical_mass(
    arm: &ArmModel,
    config: &PlantConfig,
    plans: &[AnyDofTrajectory],
) -> Option<f64> {
    plans
        .iter()
        .filter_map(|p| critical_payload(arm, config, p, &point_payload(1.0), 100.0, config.dt))
        .reduce(f64::min)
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
pub fn standard_move_sets(
    arm: &ArmModel,
    start: &[f64],
    legs: &[usize],
    seed: u64,
) -> Result<Vec<Vec<Move>>, ExperimentError> {
    let probe = Controller::new(arm.clone(), ControllerConfig::paper())?;
    let vmax = probe.max_velocity().to_vec();
    let air = PlantConfig::default();
    let mut r = SplitMix(seed);
    let mut sets = Vec::new();
    for &n in legs {
        for _attempt in 0..1000 {
            let sign: Vec<f64> = (0..3)
                .map(|j| {
                    if j != 1 && r.next_unit() < 0.5 {
                        -1.0
                    } else {
                        1.0
                    }
                })
                .collect();
            let mut p = start.to_vec();
            let mut set = Vec::new();
            for leg in 0..n {
                for j in 0..3 {
                    p[j] += sign[j] * (5.0 + 10.0 * r.next_unit()).to_radians();
                }
                let last = leg + 1 == n;
                let v: Vec<f64> = (0..p.len())
                    .map(|j| {
                        if j < 3 && !last {
                            sign[j] * vmax[j] / 3.0
                        } else {
                            0.0
                        }
                    })
                    .collect();
                set.push(Move {
                    at: 0.0,
                    position: p.clone(),
                    velocity: (!last).then_some(v),
                });
            }
            let plans = nominal_plans(arm, start, &set)?;
            let Some(mcrit) = critical_mass(arm, &air, &plans) else {
                continue;
            };
            let mut heavy = arm.clone();
            heavy.set_payload(point_payload(3.5 * mcrit))?;
            if plans
                .iter()
                .all(|p| is_feasible(&heavy, &air, p, 1000.0, 1e-2))
            {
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
        self.moves
            .last()
            .map_or(&self.start[..], |m| &m.position[..])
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
        Ok(Some(Oracle {
            plans,
            time_scale: k,
            time: k * total,
        }))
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
    pub fn run(
        &self,
        contender: Contender,
        oracle: &Oracle,
        plant: &mut Plant,
        start: &PlantSnapshot,
        horizon: f64,
    ) -> Result<(Outcome, super::Run), ExperimentError> {
        plant.restore(start)?;
        let arm = &self.arm;
        let dt = self.plant.dt;
        let r = match contender {
            Contender::StepPid => {
                let n = arm.dof();
                let mut g = vec![
                    JointGains {
                        proportional: 0.0,
                        integral: 0.0,
                        derivative: 0.0
                    };
                    n
                ];
                tuned_gains(arm, &mut g)?;
                let tmax: Vec<f64> = arm.joints().iter().map(|j| j.drive.max_torque()).collect();
                let w0: Vec<f64> = arm.joints().iter().map(|j| j.drive.no_load_speed).collect();
                let mut s = StepPid::new(dt, &g, &tmax, &w0, Default::default(), self.target())?;
                run_plain(plant, &mut s as &mut dyn JointController, horizon)?
            }
            Contender::ComputedTorque => {
                let true_arm = self.true_arm()?;
                let tmax: Vec<f64> = arm.joints().iter().map(|j| j.drive.max_torque()).collect();
                let mut ct = ComputedTorque::new(
                    true_arm.clone(),
                    true,
                    oracle.plans.clone(),
                    oracle.time_scale,
                    tuned_bandwidth(&arm.name),
                    &tmax,
                    dt,
                )?;
                if let Some(tank) = plant.medium().copied() {
                    ct = ct.with_environment(std::sync::Arc::new(
                        move |q: &[f64], qd: &[f64], out: &mut [f64]| {
                            // finite inputs: the kinematics cannot fail
                            let _ = tank.drag_efforts(&true_arm, q, qd, out);
                        },
                    ));
                }
                run_plain(plant, &mut ct, horizon)?
            }
            _ => {
                let mut cfg = ControllerConfig {
                    dt,
                    ..ControllerConfig::paper()
                };
                match contender {
                    Contender::FixedPlan => cfg.supervisor.enabled = false,
                    Contender::AbortAndHold => {
                        cfg.supervisor.action = AlarmAction::AbortAndHold;
                        cfg.alarm_error = Some(vec![0.2; arm.dof()]);
                        cfg.saturation_ticks = 0;
                    }
                    Contender::AdaptiveGravity => cfg.servo.feedforward.gravity = true,
                    Contender::AdaptiveNoOverspeed => cfg.supervisor.forbid_overspeed = true,
                    _ => {}
                }
                let mut ctl = Controller::new(arm.clone(), cfg)?;
                run(
                    plant,
                    &mut ctl,
                    &self.moves,
                    &RunOptions {
                        max_duration: horizon,
                        settle: None,
                    },
                )?
            }
        };
        let side: SensorSide = self.plant.sensors.side;
        Ok((
            evaluate(&r, &self.start, self.target(), side, &Tolerance::default()),
            r,
        ))
    }
}

/// The medium of a grid point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Medium {
    /// Air: no drag.
    Air,
    /// The whole arm in [`water_tank`].
    Water,
}

impl Medium {
    /// The medium named "air" or "water".
    pub fn from_name(name: &str) -> Option<Medium> {
        match name.trim() {
            "air" => Some(Medium::Air),
            "water" => Some(Medium::Water),
            _ => None,
        }
    }

    /// "air" or "water".
    pub fn name(&self) -> &'static str {
        match self {
            Medium::Air => "air",
            Medium::Water => "water",
        }
    }
}

/// One point of a benchmark grid: a move set, a payload λ = m/m_crit (m_crit of that set in that
/// medium), a medium and a tachometer noise level (fraction of the speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPoint {
    /// Index of the move set.
    pub set: usize,
    /// λ, dimensionless.
    pub lambda: f64,
    /// The medium.
    pub medium: Medium,
    /// Tachometer noise as a fraction of the speed (0.2 = the paper's 20 %).
    pub noise: f64,
}

impl GridPoint {
    /// The noise seed of this point: a hash of its coordinates (not of its place in the grid),
    /// so that a sweep's rows do not depend on the grid's order or on how many threads ran it.
    pub fn seed(&self) -> u64 {
        let mut h = SplitMix(0x5EED ^ self.set as u64);
        let mut mix = |x: u64| {
            h.0 ^= x;
            h.next_unit();
        };
        mix(self.lambda.to_bits());
        mix(self.medium as u64 + 1);
        mix(self.noise.to_bits());
        h.0
    }
}

/// One run of a benchmark: a grid point, a contender, the oracle's time and the outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Where in the grid.
    pub point: GridPoint,
    /// Who ran.
    pub contender: Contender,
    /// m_crit of the point's set and medium, kg.
    pub critical_mass: f64,
    /// The oracle's time, s.
    pub oracle_time: f64,
    /// How it went.
    pub outcome: Outcome,
}

/// A grid point the arm cannot do at all (it cannot hold the load), or one without a critical
/// mass (no payload up to 100 kg makes the plans infeasible).
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// Where in the grid.
    pub point: GridPoint,
    /// Why.
    pub reason: String,
}

/// Run every one of `contenders` at `point` of a grid over `sets` (moves of `arm` from `start`),
/// each from the identical plant state, for twice the oracle's time plus a second. A pure
/// function of its arguments.
pub fn run_point(
    arm: &ArmModel,
    start: &[f64],
    sets: &[Vec<Move>],
    point: GridPoint,
    contenders: &[Contender],
) -> Result<Result<Vec<Row>, Skipped>, ExperimentError> {
    let moves = sets.get(point.set).ok_or(ExperimentError::Move {
        index: point.set,
        reason: "no such move set".into(),
    })?;
    let mut plant = PlantConfig::default();
    plant.sensors.velocity_noise = point.noise;
    if point.medium == Medium::Water {
        plant.medium = Some(water_tank());
    }
    let plans = nominal_plans(arm, start, moves)?;
    let Some(mcrit) = critical_mass(arm, &plant, &plans) else {
        return Ok(Err(Skipped {
            point,
            reason: "no payload up to 100 kg makes the nominal plans infeasible".into(),
        }));
    };
    let m = point.lambda * mcrit;
    let scn = Scenario {
        arm: arm.clone(),
        start: start.to_vec(),
        moves: moves.clone(),
        payload: point_payload(m),
        plant,
        seed: point.seed(),
    };
    let Some(oracle) = scn.oracle()? else {
        return Ok(Err(Skipped {
            point,
            reason: format!("the arm cannot hold {m:.3} kg along the moves"),
        }));
    };
    let horizon = 2.0 * oracle.time + 1.0;
    let (mut p, snap) = scn.plant()?;
    let mut rows = Vec::with_capacity(contenders.len());
    for &c in contenders {
        let (outcome, _) = scn.run(c, &oracle, &mut p, &snap, horizon)?;
        rows.push(Row {
            point,
            contender: c,
            critical_mass: mcrit,
            oracle_time: oracle.time,
            outcome,
        });
    }
    Ok(Ok(rows))
}

/// The header of [`csv`]: one column per field of a [`Row`], units in the names.
pub const CSV_HEADER: &str = "set,lambda,medium,noise,controller,m_crit_kg,completed,completion_s,oracle_s,completion_over_oracle,arrival_spread_s,final_error_rad,final_link_error_rad,final_speed_rad_s,worst_tracking_rad,overshoot_rad,alarms,replans,switch_step_Nm,ordinary_step_Nm";

/// One row of [`csv`], without its newline: what `armctl sweep` and the Python `armctl.sweep`
/// both write.
pub fn csv_line(r: &Row) -> String {
    let o = &r.outcome;
    let ct = o.completion_time.unwrap_or(f64::NAN);
    format!(
        "{},{},{},{},{},{:.4},{},{:.4},{:.4},{:.4},{:.4},{:.3e},{:.3e},{:.3e},{:.3e},{:.3e},{},{},{:.3},{:.3}",
        r.point.set,
        r.point.lambda,
        r.point.medium.name(),
        r.point.noise,
        r.contender.name(),
        r.critical_mass,
        o.completed,
        ct,
        r.oracle_time,
        ct / r.oracle_time,
        o.arrival_spread.unwrap_or(f64::NAN),
        o.final_error,
        o.final_link_error,
        o.final_speed,
        o.worst_tracking_error,
        o.overshoot,
        o.alarms,
        o.replans,
        o.largest_switch_step,
        o.largest_ordinary_step
    )
}

/// The rows as CSV, one line per run, units in the header.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in rows {
        s.push_str(&csv_line(r));
        s.push('\n');
    }
    s
}

/// The points of a grid over `sets` move sets, in the benchmark's canonical order (set, then
/// medium, then noise, then payload, each in the order given): the order of `armctl sweep`'s
/// rows, and of `armctl.sweep`'s, whatever order the points were computed in.
pub fn grid_points(
    sets: usize,
    payloads: &[f64],
    media: &[Medium],
    noise: &[f64],
) -> Vec<GridPoint> {
    let mut points = Vec::new();
    for set in 0..sets {
        for &medium in media {
            for &noise in noise {
                for &lambda in payloads {
                    points.push(GridPoint {
                        set,
                        lambda,
                        medium,
                        noise,
                    });
                }
            }
        }
    }
    points
}

/// The arm of a benchmark by name: "vicarm", "puma560" or "stanford".
pub fn benchmark_arm(name: &str) -> Option<ArmModel> {
    match name {
        "vicarm" => Some(ArmModel::vicarm()),
        "puma560" => Some(ArmModel::puma560()),
        "stanford" => Some(ArmModel::stanford()),
        _ => None,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NAN, f64::max)
}

/// The benchmark's summary as a Markdown table: one line per contender present in `rows`.
pub fn summary_table(rows: &[Row]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("| controller | completed | final error median / max (mrad) | link error max (mrad) | worst tracking median (mrad) | overshoot max (mrad) | completion ÷ oracle median / max | arrival spread median / max (ms) | alarms | replans | largest step at a switch / ordinary (N·m) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for c in Contender::ALL {
        let rs: Vec<&Outcome> = rows
            .iter()
            .filter(|r| r.contender == c)
            .map(|r| &r.outcome)
            .collect();
        if rs.is_empty() {
            continue;
        }
        let ratio: Vec<f64> = rows
            .iter()
            .filter(|r| r.contender == c)
            .filter_map(|r| r.outcome.completion_time.map(|t| t / r.oracle_time))
            .collect();
        let done = rs.iter().filter(|o| o.completed).count();
        let fe: Vec<f64> = rs.iter().map(|o| 1e3 * o.final_error).collect();
        let spread: Vec<f64> = rs
            .iter()
            .filter_map(|o| o.arrival_spread.map(|x| 1e3 * x))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {}/{} ({:.0} %) | {:.3} / {:.3} | {:.2} | {:.2} | {:.2} | {:.3} / {:.3} | {:.1} / {:.1} | {} | {} | {:.2} / {:.2} |",
            c.name(),
            done,
            rs.len(),
            100.0 * done as f64 / rs.len() as f64,
            median(fe.clone()),
            max(&fe),
            max(&rs.iter().map(|o| 1e3 * o.final_link_error).collect::<Vec<_>>()),
            median(rs.iter().map(|o| 1e3 * o.worst_tracking_error).collect()),
            max(&rs.iter().map(|o| 1e3 * o.overshoot).collect::<Vec<_>>()),
            median(ratio.clone()),
            max(&ratio),
            median(spread.clone()),
            max(&spread),
            rs.iter().map(|o| o.alarms).sum::<usize>(),
            rs.iter().map(|o| o.replans).sum::<usize>(),
            max(&rs.iter().map(|o| o.largest_switch_step).collect::<Vec<_>>()),
            max(&rs.iter().map(|o| o.largest_ordinary_step).collect::<Vec<_>>())
        );
    }
    s
}

/// A Markdown table by payload: for each contender and λ, moves completed, completion ÷ oracle
/// (median / max), worst tracking error (median) and arrival spread (median).
pub fn payload_table(rows: &[Row]) -> String {
    use std::fmt::Write as _;
    let mut lambdas: Vec<f64> = rows.iter().map(|r| r.point.lambda).collect();
    lambdas.sort_by(f64::total_cmp);
    lambdas.dedup();
    let mut s = String::from("| controller |");
    for l in &lambdas {
        let _ = write!(s, " λ {l} |");
    }
    s.push_str(&format!("\n|---|{}\n", "---|".repeat(lambdas.len())));
    for c in Contender::ALL {
        if !rows.iter().any(|r| r.contender == c) {
            continue;
        }
        let _ = write!(s, "| {} |", c.name());
        for &l in &lambdas {
            let rs: Vec<&Row> = rows
                .iter()
                .filter(|r| r.contender == c && r.point.lambda == l)
                .collect();
            let done = rs.iter().filter(|r| r.outcome.completed).count();
            let ratio: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.outcome.completion_time.map(|t| t / r.oracle_time))
                .collect();
            let _ = write!(
                s,
                " {done}/{}, {:.2} / {:.2}, {:.1} mrad, {:.0} ms |",
                rs.len(),
                median(ratio.clone()),
                max(&ratio),
                median(
                    rs.iter()
                        .map(|r| 1e3 * r.outcome.worst_tracking_error)
                        .collect()
                ),
                median(
                    rs.iter()
                        .filter_map(|r| r.outcome.arrival_spread.map(|x| 1e3 * x))
                        .collect()
                )
            );
        }
        s.push('\n');
    }
    s
}
