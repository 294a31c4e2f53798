//! Controllers side by side (issue 7, item 15): the same seeded moves of the paper's arm over
//! payloads λ = m/m_crit ∈ {0, 0.5, 0.9, 1.5, 2.5}, in air and in a water tank, chained moves
//! with final velocities among them, each run from the identical plant state (one snapshot per
//! grid point) by
//!
//! (a) PID to a step target, no plan; (b) PID on the fixed nominal plan; (c) the industrial
//! trajectory controller (abort and hold the measured position when a path error passes
//! 0.2 rad); (d) computed torque with the exact model, payload and medium on the oracle-time
//! plan; (e) the paper's adaptive scheme at its defaults; (f) (e) with gravity feed-forward from
//! the nominal model.
//!
//! Prints the summary and the table by payload, and writes one CSV row per run to
//! `target/controllers.csv` (or the path given as the first argument). The machinery is the
//! library's (`armctl::experiment::compare`), which `armctl sweep` runs over larger grids on
//! every core. Run: `cargo bench -p armctl --bench controllers`.

use armctl::arm::ArmModel;
use armctl::experiment::compare::{
    csv, payload_table, run_point, standard_move_sets, summary_table, Contender, GridPoint, Medium,
};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
const LAMBDAS: [f64; 5] = [0.0, 0.5, 0.9, 1.5, 2.5];

fn main() {
    let csv_path = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_else(|| "target/controllers.csv".into());
    let arm = ArmModel::vicarm();
    // three single moves, two chains of two and one of three
    let sets = standard_move_sets(&arm, &Q0, &[1, 1, 1, 2, 2, 3], 20261214).unwrap();
    let started = std::time::Instant::now();
    let mut rows = Vec::new();
    let mut crit = Vec::new();
    for set in 0..sets.len() {
        for medium in [Medium::Air, Medium::Water] {
            for lambda in LAMBDAS {
                match run_point(
                    &arm,
                    &Q0,
                    &sets,
                    GridPoint {
                        set,
                        lambda,
                        medium,
                        noise: 0.2,
                    },
                    &Contender::ALL,
                )
                .unwrap()
                {
                    Ok(r) => {
                        if lambda == 0.0 {
                            crit.push(format!(
                                "{}/{}: {:.3}",
                                set,
                                medium.name(),
                                r[0].critical_mass
                            ));
                        }
                        rows.extend(r);
                    }
                    Err(s) => println!("skipped {:?}: {}", s.point, s.reason),
                }
            }
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    if let Some(dir) = std::path::Path::new(&csv_path).parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    std::fs::write(&csv_path, csv(&rows)).unwrap();
    println!("{} runs ({} move sets × λ {:?} × air/water × {} controllers) in {elapsed:.1} s; CSV: {csv_path}", rows.len(), sets.len(), LAMBDAS, Contender::ALL.len());
    println!("m_crit per set and medium (kg): {}\n", crit.join(", "));
    println!("{}", summary_table(&rows));
    println!("By payload (air and water together): moves completed, completion ÷ oracle median / max, worst tracking error median, arrival spread median\n");
    println!("{}", payload_table(&rows));
}
