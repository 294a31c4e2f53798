//! Controllers side by side (issue 7, item 15): the same seeded moves of the paper's arm over
//! payloads λ = m/m_crit ∈ {0, 0.5, 0.9, 1.5, 2.5}, in air and in a water tank, chained moves
//! with final velocities among them, each run from the identical plant state by
//!
//! (a) PID to a step target, no plan; (b) PID on the fixed nominal plan; (c) the industrial
//! trajectory controller (abort and hold the measured position when a path error passes
//! 0.2 rad); (d) computed torque with the exact model and payload on the oracle-time plan;
//! (e) the paper's adaptive scheme at its defaults; (f) (e) with gravity feed-forward from the
//! nominal model.
//!
//! Prints one table (aggregated per controller) and writes one CSV row per run to
//! `target/controllers.csv` (or the path given as the first argument).
//! Run: `cargo bench -p armctl --bench controllers`.

use armctl::arm::{ArmModel, Payload};
use armctl::control::baseline::{ComputedTorque, StepPid};
use armctl::control::limits::tuned_bandwidth;
use armctl::control::{AlarmAction, Controller, ControllerConfig, JointController, JointGains};
use armctl::experiment::metrics::{evaluate, Outcome, Tolerance};
use armctl::experiment::oracle::{critical_payload, is_feasible, oracle_time_scale};
use armctl::experiment::{run, run_plain, Move, RunOptions};
use armctl::plan::DynTrajectory;
use armctl::signals::Measurement;
use armctl::sim::{Plant, PlantConfig, SensorSide, WaterTank};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
const LAMBDAS: [f64; 5] = [0.0, 0.5, 0.9, 1.5, 2.5];
const NAMES: [&str; 6] = ["a step PID", "b PID on the fixed plan", "c abort and hold", "d computed torque", "e adaptive", "f adaptive + gravity ff"];

/// A small deterministic generator (splitmix64), so the moves do not depend on a crate's
/// version.
struct Seq(u64);
impl Seq {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Six sets of moves of joints 0–2 from Q0: three single moves, two chains of two and one of
/// three, the chained ones passing their intermediate targets at a third of the velocity limit,
/// each joint moving 5–15° per leg in a direction drawn once per set. The shoulder (joint 1)
/// always lifts, and a set is kept only if the arm can still hold 3.5 m_crit still along its
/// whole path: λ = 2.5 must stay within what the true arm can do at all, for any controller
/// (a lowering move's m_crit is about as heavy as the arm can hold).
fn move_sets(arm: &ArmModel, vmax: &[f64]) -> Vec<Vec<Move>> {
    let mut r = Seq(20261214);
    let mut sets = Vec::new();
    let air = PlantConfig::default();
    for legs in [1, 1, 1, 2, 2, 3] {
        loop {
            let sign: Vec<f64> = (0..3).map(|j| if j != 1 && r.next() < 0.5 { -1.0 } else { 1.0 }).collect();
            let mut p = Q0;
            let mut set = Vec::new();
            for leg in 0..legs {
                for j in 0..3 {
                    p[j] += sign[j] * (5.0 + 10.0 * r.next()).to_radians();
                }
                let last = leg + 1 == legs;
                let v: Vec<f64> = (0..6).map(|j| if j < 3 && !last { sign[j] * vmax[j] / 3.0 } else { 0.0 }).collect();
                set.push(Move { at: 0.0, position: p.to_vec(), velocity: (!last).then_some(v) });
            }
            let plans = nominal(arm, &set);
            let mcrit = plans.iter().filter_map(|p| critical_payload(arm, &air, p, &shape(), 100.0, 1e-3)).fold(f64::INFINITY, f64::min);
            let mut heavy = arm.clone();
            heavy.set_payload(payload(3.5 * mcrit)).unwrap();
            if plans.iter().all(|p| is_feasible(&heavy, &air, p, 1000.0, 1e-2)) {
                sets.push(set);
                break;
            }
        }
    }
    sets
}

/// The whole arm in water: drag light enough that the nominal plans stay feasible without a
/// payload (a heavier tank makes them infeasible by itself, and λ = m/m_crit means nothing),
/// heavy enough to take a good part of the margin (m_crit falls by a third to a half).
fn water() -> WaterTank {
    WaterTank { min: [-2.0, -2.0, -2.0], max: [2.0, 2.0, 2.0], linear_drag: 0.5, quadratic_drag: 1.0 }
}

fn shape() -> Payload {
    Payload { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::identity() * 4e-4 }
}

fn payload(m: f64) -> Payload {
    let s = shape();
    Payload { mass: m, com: s.com, inertia: s.inertia * m }
}

/// The nominal plans of a set, as the controller checks them (from Q0 at rest).
fn nominal(arm: &ArmModel, set: &[Move]) -> Vec<DynTrajectory> {
    let mut c = Controller::new(arm.clone(), ControllerConfig::default()).unwrap();
    c.update(0.0, &Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap()).unwrap();
    set.iter().map(|m| c.move_to(&m.position, m.velocity.as_deref()).unwrap().trajectory).collect()
}

struct Row {
    set: usize,
    lambda: f64,
    water: bool,
    controller: usize,
    oracle: f64,
    o: Outcome,
}

fn median(v: &mut [f64]) -> f64 {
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

fn main() {
    let csv_path = std::env::args().skip(1).find(|a| !a.starts_with('-')).unwrap_or_else(|| "target/controllers.csv".into());
    let arm = ArmModel::vicarm();
    let dt = 1e-3;
    let probe = Controller::new(arm.clone(), ControllerConfig::default()).unwrap();
    let tmax = probe.max_torque().to_vec();
    let sets = move_sets(&arm, probe.max_velocity());
    let mut rows = Vec::new();
    let mut mcrits = Vec::new();
    let started = std::time::Instant::now();
    for (si, set) in sets.iter().enumerate() {
        let plans = nominal(&arm, set);
        let total: f64 = plans.iter().map(|p| p.duration()).sum();
        let target = set.last().unwrap().position.clone();
        for water_on in [false, true] {
            let mut pc = PlantConfig::default();
            if water_on {
                pc.medium = Some(water());
            }
            let mcrit = plans.iter().filter_map(|p| critical_payload(&arm, &pc, p, &shape(), 100.0, dt)).fold(f64::INFINITY, f64::min);
            mcrits.push(mcrit);
            for (li, &lambda) in LAMBDAS.iter().enumerate() {
                let m = lambda * mcrit;
                let mut true_arm = arm.clone();
                true_arm.set_payload(payload(m)).unwrap();
                let Some(k) = plans.iter().map(|p| oracle_time_scale(&true_arm, &pc, p, dt)).try_fold(1.0f64, |a, k| k.map(|k| a.max(k))) else {
                    println!("set {si}, λ {lambda}, {}: the arm cannot hold {m:.2} kg there; skipped", if water_on { "water" } else { "air" });
                    continue;
                };
                let oracle = k * total;
                let horizon = 2.0 * oracle + 1.0;
                let seed = 1000 * si as u64 + 10 * li as u64 + water_on as u64;
                let fresh = || {
                    let mut p = Plant::new(arm.clone(), pc, seed).unwrap();
                    p.reset(&Q0, &[0.0; 6]).unwrap();
                    p.set_payload(payload(m)).unwrap();
                    p
                };
                for c in 0..6 {
                    let mut plant = fresh();
                    let r = match c {
                        0 => {
                            let mut g = vec![JointGains { proportional: 0.0, integral: 0.0, derivative: 0.0 }; 6];
                            armctl::control::limits::tuned_gains(&arm, &mut g).unwrap();
                            let w0: Vec<f64> = arm.joints().iter().map(|j| j.drive.no_load_speed).collect();
                            let mut s = StepPid::new(dt, &g, &tmax, &w0, Default::default(), &target).unwrap();
                            run_plain(&mut plant, &mut s as &mut dyn JointController, horizon).unwrap()
                        }
                        3 => {
                            let w = tuned_bandwidth(&arm.name);
                            let mut ct = ComputedTorque::new(true_arm.clone(), true, plans.clone(), k, w, &tmax, dt).unwrap();
                            if let Some(tank) = pc.medium {
                                let model = true_arm.clone();
                                ct = ct.with_environment(std::sync::Arc::new(move |q: &[f64], qd: &[f64], out: &mut [f64]| {
                                    let _ = tank.drag_efforts(&model, q, qd, out);
                                }));
                            }
                            run_plain(&mut plant, &mut ct, horizon).unwrap()
                        }
                        _ => {
                            let mut cfg = ControllerConfig::default();
                            match c {
                                1 => cfg.supervisor.enabled = false,
                                2 => {
                                    cfg.supervisor.action = AlarmAction::AbortAndHold;
                                    cfg.alarm_error = Some(vec![0.2; 6]);
                                    cfg.saturation_ticks = 0;
                                }
                                5 => cfg.servo.feedforward.gravity = true,
                                _ => {}
                            }
                            let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
                            run(&mut plant, &mut ctl, set, &RunOptions { max_duration: horizon, settle: None }).unwrap()
                        }
                    };
                    let o = evaluate(&r, &Q0, &target, SensorSide::Motor, &Tolerance::default());
                    if let Ok(d) = std::env::var("ARMCTL_BENCH_DEBUG") {
                        if d == format!("{si},{lambda},{},{c}", if water_on { "water" } else { "air" }) {
                            println!("target {target:?}, m = {m:.3} kg, oracle {oracle:.3} s");
                            for e in &r.events {
                                println!("{:8.4} {:?}", e.time, e.kind);
                            }
                            println!("{o:?}");
                        }
                    }
                    rows.push(Row { set: si, lambda, water: water_on, controller: c, oracle, o });
                }
            }
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    // one CSV row per run
    let mut csv = String::from("set,lambda,medium,controller,completed,completion_s,oracle_s,ratio,arrival_spread_s,final_error_rad,final_link_error_rad,final_speed_rad_s,worst_tracking_rad,overshoot_rad,alarms,replans,switch_step_Nm,ordinary_step_Nm\n");
    for r in &rows {
        let o = &r.o;
        let ct = o.completion_time.unwrap_or(f64::NAN);
        writeln!(
            csv,
            "{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.3e},{:.3e},{:.3e},{:.3e},{:.3e},{},{},{:.3},{:.3}",
            r.set,
            r.lambda,
            if r.water { "water" } else { "air" },
            NAMES[r.controller],
            o.completed,
            ct,
            r.oracle,
            ct / r.oracle,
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
        .unwrap();
    }
    if let Some(dir) = std::path::Path::new(&csv_path).parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    std::fs::write(&csv_path, csv).unwrap();
    println!("{} runs ({} move sets × λ {:?} × air/water × 6 controllers) in {:.1} s; CSV: {csv_path}", rows.len(), sets.len(), LAMBDAS, elapsed);
    println!("m_crit per set, air / water (kg): {}\n", (0..sets.len()).map(|s| format!("{:.3} / {:.3}", mcrits[2 * s], mcrits[2 * s + 1])).collect::<Vec<_>>().join(", "));
    println!("| controller | completed | final error median / max (mrad) | link error max (mrad) | worst tracking median (mrad) | overshoot max (mrad) | completion ÷ oracle median / max | arrival spread median / max (ms) | alarms | replans | largest step at a switch / ordinary (N·m) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for c in 0..6 {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.controller == c).collect();
        let done = rs.iter().filter(|r| r.o.completed).count();
        let mut fe: Vec<f64> = rs.iter().map(|r| 1e3 * r.o.final_error).collect();
        let le: Vec<f64> = rs.iter().map(|r| 1e3 * r.o.final_link_error).collect();
        let mut wt: Vec<f64> = rs.iter().map(|r| 1e3 * r.o.worst_tracking_error).collect();
        let os: Vec<f64> = rs.iter().map(|r| 1e3 * r.o.overshoot).collect();
        let mut ratio: Vec<f64> = rs.iter().filter_map(|r| r.o.completion_time.map(|t| t / r.oracle)).collect();
        let mut spread: Vec<f64> = rs.iter().filter_map(|r| r.o.arrival_spread.map(|s| 1e3 * s)).collect();
        let alarms: usize = rs.iter().map(|r| r.o.alarms).sum();
        let replans: usize = rs.iter().map(|r| r.o.replans).sum();
        let sw = max(&rs.iter().map(|r| r.o.largest_switch_step).collect::<Vec<_>>());
        let ord = max(&rs.iter().map(|r| r.o.largest_ordinary_step).collect::<Vec<_>>());
        println!(
            "| {} | {}/{} ({:.0} %) | {:.3} / {:.3} | {:.2} | {:.2} | {:.2} | {:.3} / {:.3} | {:.1} / {:.1} | {} | {} | {:.2} / {:.2} |",
            NAMES[c],
            done,
            rs.len(),
            100.0 * done as f64 / rs.len() as f64,
            median(&mut fe),
            max(&fe),
            max(&le),
            median(&mut wt),
            max(&os),
            median(&mut ratio.clone()),
            max(&ratio),
            median(&mut spread.clone()),
            max(&spread),
            alarms,
            replans,
            sw,
            ord
        );
        let _ = (&mut ratio, &mut spread);
    }
    println!("\nBy payload, air and water together (λ = m/m_crit):\n");
    print!("| controller |");
    for l in LAMBDAS {
        print!(" λ {l}: done, ÷ oracle med / max, worst \\|E₁\\| med (mrad), spread med (ms) |");
    }
    println!();
    println!("|---|{}", "---|".repeat(LAMBDAS.len()));
    for c in 0..6 {
        print!("| {} |", NAMES[c]);
        for l in LAMBDAS {
            let rs: Vec<&Row> = rows.iter().filter(|r| r.controller == c && r.lambda == l).collect();
            let done = rs.iter().filter(|r| r.o.completed).count();
            let mut ratio: Vec<f64> = rs.iter().filter_map(|r| r.o.completion_time.map(|t| t / r.oracle)).collect();
            let mut wt: Vec<f64> = rs.iter().map(|r| 1e3 * r.o.worst_tracking_error).collect();
            let mut spread: Vec<f64> = rs.iter().filter_map(|r| r.o.arrival_spread.map(|s| 1e3 * s)).collect();
            print!(" {}/{}, {:.2} / {:.2}, {:.1}, {:.0} |", done, rs.len(), median(&mut ratio.clone()), max(&ratio), median(&mut wt), median(&mut spread));
            let _ = &mut ratio;
        }
        println!();
    }
}
