//! What writing the run log costs the closed loop: the paper's plant and controller on a 10 s
//! move (10 000 ticks at 1 kHz), without a log, with the CSV sink, with the MCAP sink, and
//! with both, each writing as the run goes with the default flush policy (every 100 ticks).
//! The aim: no sink makes the loop more than 2× slower.
//!
//! `cargo bench -p armctl --bench log`

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::{run_scheduled, Move, RunOptions};
use armctl::log::{CsvSink, FlushPolicy, LogHeader, McapSink, Recorder, RunSink};
use armctl::sim::{Plant, PlantConfig};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn setup() -> (Plant, Controller, Vec<Move>) {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 11).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant.set_payload(Payload::from_components(2.0, [0.0; 3], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0])).unwrap();
    // slow enough that the move takes the whole 10 s: 1 rad at 0.1 rad/s
    let config = ControllerConfig { max_velocity: Some(vec![0.1; 6]), ..ControllerConfig::default() };
    let ctl = Controller::new(arm, config).unwrap();
    let target = [1.0, 0.6, -0.1, 0.0, 0.0, 0.0];
    (plant, ctl, vec![Move::to(&target)])
}

const OPTIONS: RunOptions = RunOptions { max_duration: 10.0, settle: None };

fn run_plain() -> usize {
    let (mut plant, mut ctl, moves) = setup();
    let mut n = 0;
    run_scheduled(&mut plant, &mut ctl, &moves, &[], &OPTIONS, |t, e| {
        black_box((t, e));
        n += 1;
        Ok(())
    })
    .unwrap();
    n
}

fn run_logged<S: RunSink>(sink: S) -> usize {
    let (mut plant, mut ctl, moves) = setup();
    let mut rec = Recorder::new(sink, FlushPolicy::default());
    run_scheduled(&mut plant, &mut ctl, &moves, &[], &OPTIONS, |t, e| rec.record(t, e).map(|_| ()).map_err(|e| e.to_string())).unwrap();
    let n = rec.ticks() as usize;
    rec.finish().unwrap();
    n
}

fn csv(dir: &Path, h: &LogHeader) -> CsvSink {
    CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), h).unwrap()
}

fn mcap(dir: &Path, h: &LogHeader) -> McapSink {
    McapSink::create(dir.join("run.mcap"), h).unwrap()
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("armctl-bench-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let h = LogHeader::new(&ArmModel::vicarm(), 1e-3);
    assert_eq!(run_plain(), 10_000);
    let mut g = c.benchmark_group("closed_loop_10s");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    g.bench_function("no_log", |b| b.iter(run_plain));
    g.bench_function("csv", |b| b.iter(|| run_logged(csv(&dir, &h))));
    g.bench_function("mcap", |b| b.iter(|| run_logged(mcap(&dir, &h))));
    g.bench_function("csv_and_mcap", |b| b.iter(|| run_logged((csv(&dir, &h), mcap(&dir, &h)))));
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
