//! `armctl sweep`: the controller benchmark over a grid of move sets, payloads, media and noise
//! levels, on every core.
//!
//! Each grid point is a pure function of its coordinates (its noise seed is hashed from them,
//! `GridPoint::seed`), so the rows do not depend on how many threads ran them, nor in which
//! order; they are written in the grid's order whatever the schedule.

use armctl::experiment::compare::{
    benchmark_arm, csv, grid_points, payload_table, run_point, standard_move_sets, summary_table,
    Contender, Medium,
};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::Path;

/// What to sweep.
pub struct Grid {
    pub arm: String,
    pub start: Vec<f64>,
    /// Moves per set (1: a single move; 2, 3: chains).
    pub legs: Vec<usize>,
    pub payloads: Vec<f64>,
    pub media: Vec<Medium>,
    pub noise: Vec<f64>,
    pub contenders: Vec<Contender>,
    pub seed: u64,
    pub threads: Option<usize>,
    pub progress: bool,
}

pub fn parse_contenders(s: &str) -> Result<Vec<Contender>, String> {
    if s == "all" {
        return Ok(Contender::ALL.to_vec());
    }
    s.split(',')
        .map(|c| Contender::from_code(c).ok_or_else(|| format!("unknown controller {:?}: give a–g (or step, fixed, abort, oracle, adaptive, adaptive-gravity, no-overspeed), or all", c.trim())))
        .collect()
}

pub fn parse_media(s: &str) -> Result<Vec<Medium>, String> {
    s.split(',')
        .map(|m| {
            Medium::from_name(m)
                .ok_or_else(|| format!("unknown medium {:?}: give air and/or water", m.trim()))
        })
        .collect()
}

pub fn parse_list<T: std::str::FromStr>(what: &str, s: &str) -> Result<Vec<T>, String> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<T>()
                .map_err(|_| format!("{what}: {x:?} is not a number"))
        })
        .collect()
}

/// Run the sweep, print its tables, write its CSV to `csv_path`.
pub fn run(grid: &Grid, csv_path: &Path) -> Result<(), String> {
    let Some(arm) = benchmark_arm(&grid.arm) else {
        return Err(format!(
            "unknown arm {:?}: vicarm, puma560 or stanford",
            grid.arm
        ));
    };
    if grid.start.len() != arm.dof() {
        return Err(format!(
            "--start has {} entries, the arm has {} joints",
            grid.start.len(),
            arm.dof()
        ));
    }
    for &l in &grid.payloads {
        if !(l.is_finite() && l >= 0.0) {
            return Err(format!("payload λ = {l} must be finite and non-negative"));
        }
    }
    for &n in &grid.noise {
        if !(n.is_finite() && n >= 0.0) {
            return Err(format!("noise {n} must be finite and non-negative"));
        }
    }
    let sets =
        standard_move_sets(&arm, &grid.start, &grid.legs, grid.seed).map_err(|e| e.to_string())?;
    let points = grid_points(sets.len(), &grid.payloads, &grid.media, &grid.noise);
    let bar = if grid.progress {
        ProgressBar::new(points.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} grid points, {elapsed} elapsed, {eta} to go",
        )
        .map_err(|e| e.to_string())?,
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(grid.threads.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    let started = std::time::Instant::now();
    let results: Vec<_> = pool.install(|| {
        points
            .par_iter()
            .map(|&p| {
                let r = run_point(&arm, &grid.start, &sets, p, &grid.contenders);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut rows = Vec::new();
    for r in results {
        match r.map_err(|e| e.to_string())? {
            Ok(rs) => rows.extend(rs),
            Err(s) => println!(
                "skipped set {}, λ {}, {}, noise {}: {}",
                s.point.set,
                s.point.lambda,
                s.point.medium.name(),
                s.point.noise,
                s.reason
            ),
        }
    }
    if let Some(dir) = csv_path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(csv_path, csv(&rows)).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    println!(
        "{} runs: {} move sets × {} payloads × {} media × {} noise levels × {} controllers, in {:.1} s on {} threads; CSV: {}\n",
        rows.len(),
        sets.len(),
        grid.payloads.len(),
        grid.media.len(),
        grid.noise.len(),
        grid.contenders.len(),
        started.elapsed().as_secs_f64(),
        pool.current_num_threads(),
        csv_path.display()
    );
    println!("{}", summary_table(&rows));
    println!("By payload λ = m/m_crit: moves completed, completion ÷ oracle median / max, worst tracking error median, arrival spread median\n");
    println!("{}", payload_table(&rows));
    Ok(())
}
