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

use armctl::arm::ArmModel;
use armctl::experiment::compare::{critical_mass, nominal_plans, point_payload, standard_move_sets, water_tank, Contender, Scenario};
use armctl::experiment::metrics::Outcome;
use armctl::sim::PlantConfig;
use std::fmt::Write as _;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
const LAMBDAS: [f64; 5] = [0.0, 0.5, 0.9, 1.5, 2.5];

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
    // three single moves, two chains of two and one of three
    let sets = standard_move_sets(&arm, &Q0, &[1, 1, 1, 2, 2, 3], 20261214).unwrap();
    let mut rows = Vec::new();
    let mut mcrits = Vec::new();
    let started = std::time::Instant::now();
    for (si, set) in sets.iter().enumerate() {
        let plans = nominal_plans(&arm, &Q0, set).unwrap();
        for water_on in [false, true] {
            let mut pc = PlantConfig::default();
            if water_on {
                pc.medium = Some(water_tank());
            }
            let mcrit = critical_mass(&arm, &pc, &plans).unwrap();
            mcrits.push(mcrit);
            for (li, &lambda) in LAMBDAS.iter().enumerate() {
                let m = lambda * mcrit;
                let scn = Scenario { arm: arm.clone(), start: Q0.to_vec(), moves: set.clone(), payload: point_payload(m), plant: pc, seed: 1000 * si as u64 + 10 * li as u64 + water_on as u64 };
                let Some(oracle) = scn.oracle().unwrap() else {
                    println!("set {si}, λ {lambda}, {}: the arm cannot hold {m:.2} kg there; skipped", if water_on { "water" } else { "air" });
                    continue;
                };
                let horizon = 2.0 * oracle.time + 1.0;
                // every contender from the identical plant state
                let (mut plant, start) = scn.plant().unwrap();
                for (c, &contender) in Contender::ALL.iter().enumerate() {
                    let (o, r) = scn.run(contender, &oracle, &mut plant, &start, horizon).unwrap();
                    if let Ok(d) = std::env::var("ARMCTL_BENCH_DEBUG") {
                        if d == format!("{si},{lambda},{},{c}", if water_on { "water" } else { "air" }) {
                            println!("target {:?}, m = {m:.3} kg, oracle {:.3} s", scn.target(), oracle.time);
                            for e in &r.events {
                                println!("{:8.4} {:?}", e.time, e.kind);
                            }
                            println!("{o:?}");
                        }
                    }
                    rows.push(Row { set: si, lambda, water: water_on, controller: c, oracle: oracle.time, o });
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
            Contender::ALL[r.controller].name(),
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
            Contender::ALL[c].name(),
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
        print!("| {} |", Contender::ALL[c].name());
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
