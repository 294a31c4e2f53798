//! What writing the run log costs the closed loop: the paper's plant and controller on a 10 s
//! move (10 000 ticks at 1 kHz), without a log, with the CSV sink, with the MCAP sink, and
//! with both, each writing as the run goes with the default flush policy (every 100 ticks).
//! The aim: no sink makes the loop more than 2× slower. Files are created (the last run's
//! removed) outside the timing; the run, its flushes and the final write are timed. Before
//! criterion's groups, the four are also run interleaved, round after round, and the fastest
//! of each printed: on a machine shared with other work, ratios from one moment of load. The
//! same sinks written by a [`BackgroundRecorder`]'s thread follow, timed until the writer has
//! written its last byte, and the queue alone (a sink that writes nothing): what the loop
//! itself pays.
//!
//! `cargo bench -p armctl --bench log`

use armctl::arm::{ArmModel, Payload};
use armctl::control::Event;
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::Tick;
use armctl::experiment::{run_scheduled, Move, RunOptions};
use armctl::log::{
    BackgroundRecorder, CsvSink, FlushPolicy, LogError, LogHeader, McapSink, Recorder, RunSink,
};
use armctl::sim::{Plant, PlantConfig};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn setup() -> (Plant, Controller, Vec<Move>) {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 11).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0; 3],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    // slow enough that the move takes the whole 10 s: 1 rad at 0.1 rad/s
    let config = ControllerConfig {
        max_velocity: Some(vec![0.1; 6]),
        ..ControllerConfig::paper()
    };
    let ctl = Controller::new(arm, config).unwrap();
    let target = [1.0, 0.6, -0.1, 0.0, 0.0, 0.0];
    (plant, ctl, vec![Move::to(&target)])
}

const OPTIONS: RunOptions = RunOptions {
    max_duration: 10.0,
    settle: None,
};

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
    run_scheduled(&mut plant, &mut ctl, &moves, &[], &OPTIONS, |t, e| {
        rec.record(t, e).map(|_| ()).map_err(|e| e.to_string())
    })
    .unwrap();
    let n = rec.ticks() as usize;
    rec.finish().unwrap();
    n
}

/// The same run, its log written by a [`BackgroundRecorder`]'s thread; timed to the end of
/// `finish`, that is until the last byte is written.
fn run_background<S: RunSink + Send + 'static>(sink: S) -> (usize, u64) {
    let (mut plant, mut ctl, moves) = setup();
    let mut rec = BackgroundRecorder::new(sink, FlushPolicy::default()).unwrap();
    run_scheduled(&mut plant, &mut ctl, &moves, &[], &OPTIONS, |t, e| {
        rec.record(t, e).map_err(|e| e.to_string())
    })
    .unwrap();
    let n = rec.ticks() as usize;
    let waits = rec.waits();
    rec.finish().unwrap();
    (n, waits)
}

/// A sink that writes nothing: through a [`BackgroundRecorder`], what the queue alone costs
/// the loop.
struct NullSink;

impl RunSink for NullSink {
    fn tick(&mut self, _: u64, t: &Tick) -> Result<(), LogError> {
        black_box(t);
        Ok(())
    }
    fn event(&mut self, _: u64, e: &Event) -> Result<(), LogError> {
        black_box(e);
        Ok(())
    }
    fn flush(&mut self) -> Result<(), LogError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), LogError> {
        Ok(())
    }
}

/// A fresh CSV sink: the last run's files are removed first (ext4 flushes a file truncated
/// and rewritten at close, which a new log never is), outside the timing.
fn csv(dir: &Path, h: &LogHeader) -> CsvSink {
    let _ = std::fs::remove_file(dir.join("ticks.csv"));
    let _ = std::fs::remove_file(dir.join("events.csv"));
    CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), h).unwrap()
}

fn mcap(dir: &Path, h: &LogHeader) -> McapSink {
    let _ = std::fs::remove_file(dir.join("run.mcap"));
    McapSink::create(dir.join("run.mcap"), h).unwrap()
}

/// The runs interleaved, round after round, each one's fastest kept: on a machine shared
/// with other work, ratios taken from one moment of load rather than from several.
fn interleaved(dir: &Path, h: &LogHeader) {
    const NAMES: [&str; 7] = [
        "no log",
        "csv",
        "mcap",
        "csv + mcap",
        "queue only (bg)",
        "mcap (bg)",
        "csv + mcap (bg)",
    ];
    let mut best = [f64::INFINITY; NAMES.len()];
    let mut waits = [0u64; NAMES.len()];
    for _ in 0..9 {
        for (k, slot) in best.iter_mut().enumerate() {
            let (t, (n, w)) = match k {
                0 => {
                    let t = std::time::Instant::now();
                    (t, (run_plain(), 0))
                }
                1 => {
                    let s = csv(dir, h);
                    (std::time::Instant::now(), (run_logged(s), 0))
                }
                2 => {
                    let s = mcap(dir, h);
                    (std::time::Instant::now(), (run_logged(s), 0))
                }
                3 => {
                    let s = (csv(dir, h), mcap(dir, h));
                    (std::time::Instant::now(), (run_logged(s), 0))
                }
                4 => (std::time::Instant::now(), run_background(NullSink)),
                5 => {
                    let s = mcap(dir, h);
                    (std::time::Instant::now(), run_background(s))
                }
                _ => {
                    let s = (csv(dir, h), mcap(dir, h));
                    (std::time::Instant::now(), run_background(s))
                }
            };
            assert_eq!(n, 10_000);
            *slot = slot.min(t.elapsed().as_secs_f64());
            waits[k] = waits[k].max(w);
        }
    }
    println!("interleaved, fastest of 9 rounds, 10 s closed loop (10 000 ticks); (bg): written by a background thread, timed to its last byte; waits: most ticks of a round that found the queue full:");
    for ((name, t), w) in NAMES.iter().zip(best).zip(waits) {
        println!(
            "  {name:<16} {:8.2} ms  {:5.2} µs/tick  {:4.2}x  waits {w}",
            t * 1e3,
            t * 1e2,
            t / best[0]
        );
    }
}

/// One run's ticks fed to a [`Recorder`] over `sink` as fast as it takes them: seconds.
fn replay_time<S: RunSink>(sink: S, ticks: &[Tick], events: &[Event]) -> f64 {
    let mut r = Recorder::new(sink, FlushPolicy::default());
    let t0 = std::time::Instant::now();
    let mut e = 0;
    for t in ticks {
        let from = e;
        while e < events.len() && events[e].time <= t.time {
            e += 1;
        }
        r.record(t, &events[from..e]).unwrap();
    }
    r.finish().unwrap();
    t0.elapsed().as_secs_f64()
}

/// The sinks alone, no simulation: one run's ticks recorded, then fed to a [`Recorder`] as
/// fast as it takes them (fastest of nine): what the writer itself costs per tick, in the loop
/// or on its own thread.
fn sinks_alone(dir: &Path, h: &LogHeader) {
    let (mut plant, mut ctl, moves) = setup();
    let mut ticks = Vec::with_capacity(10_000);
    let events = run_scheduled(&mut plant, &mut ctl, &moves, &[], &OPTIONS, |t, _| {
        ticks.push(*t);
        Ok(())
    })
    .unwrap();
    let mut best = [f64::INFINITY; 3];
    for _ in 0..9 {
        best[0] = best[0].min(replay_time(csv(dir, h), &ticks, &events));
        best[1] = best[1].min(replay_time(mcap(dir, h), &ticks, &events));
        best[2] = best[2].min(replay_time((csv(dir, h), mcap(dir, h)), &ticks, &events));
    }
    println!("the sinks alone, one run's 10 000 ticks replayed (fastest of 9): csv {:.2} µs/tick, mcap {:.2} µs/tick, both {:.2} µs/tick", best[0] * 1e2, best[1] * 1e2, best[2] * 1e2);
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("armctl-bench-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let h = LogHeader::new(&ArmModel::vicarm(), 1e-3);
    assert_eq!(run_plain(), 10_000);
    interleaved(&dir, &h);
    sinks_alone(&dir, &h);
    let mut g = c.benchmark_group("closed_loop_10s");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    g.bench_function("no_log", |b| b.iter(run_plain));
    g.bench_function("csv", |b| {
        b.iter_batched(|| csv(&dir, &h), run_logged, BatchSize::PerIteration)
    });
    g.bench_function("mcap", |b| {
        b.iter_batched(|| mcap(&dir, &h), run_logged, BatchSize::PerIteration)
    });
    g.bench_function("csv_and_mcap", |b| {
        b.iter_batched(
            || (csv(&dir, &h), mcap(&dir, &h)),
            run_logged,
            BatchSize::PerIteration,
        )
    });
    g.bench_function("mcap_background", |b| {
        b.iter_batched(|| mcap(&dir, &h), run_background, BatchSize::PerIteration)
    });
    g.bench_function("csv_and_mcap_background", |b| {
        b.iter_batched(
            || (csv(&dir, &h), mcap(&dir, &h)),
            run_background,
            BatchSize::PerIteration,
        )
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
