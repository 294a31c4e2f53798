//! Writing the run log allocates nothing per tick: the CSV sink nothing at all once its
//! buffers have their size (flushes included), the MCAP sink only what the `mcap` writer
//! keeps per chunk (its message indexes), less than one allocation a tick.

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::{run, Move, RunOptions};
use armctl::log::{CsvSink, FlushPolicy, LogHeader, McapSink, Recorder, RunSink};
use armctl::sim::{Plant, PlantConfig};
use std::time::Duration;

fn ticks() -> armctl::experiment::Run {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 3).unwrap();
    plant
        .reset(&[0.0, 0.3, -0.4, 0.0, 0.0, 0.0], &[0.0; 6])
        .unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0; 3],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut ctl = Controller::new(arm, ControllerConfig::paper()).unwrap();
    run(
        &mut plant,
        &mut ctl,
        &[Move::to(&[0.3, 0.6, -0.2, 0.0, 0.0, 0.0])],
        &RunOptions {
            max_duration: 2.5,
            settle: None,
        },
    )
    .unwrap()
}

/// Allocations while `rec` takes ticks 500..2500 (after 500 to let the buffers grow), events
/// included; flushes by tick count only.
fn count<S: RunSink>(rec: &mut Recorder<S>, r: &armctl::experiment::Run) -> usize {
    let mut e = 0;
    let mut feed = |rec: &mut Recorder<S>, t: &armctl::experiment::Tick| {
        let from = e;
        while e < r.events.len() && r.events[e].time <= t.time {
            e += 1;
        }
        rec.record(t, &r.events[from..e]).unwrap();
    };
    for t in &r.ticks[..500] {
        feed(rec, t);
    }
    let before = allocations();
    for t in &r.ticks[500..] {
        feed(rec, t);
    }
    allocations() - before
}

const POLICY: FlushPolicy = FlushPolicy {
    ticks: 100,
    wall: Duration::from_secs(3600),
};

#[test]
fn the_sinks_allocate_nothing_per_tick() {
    let r = ticks();
    assert_eq!(r.ticks.len(), 2500);
    let dir = std::env::temp_dir().join(format!("armctl-log-alloc-{}", std::process::id()));
    let h = LogHeader::new(&ArmModel::vicarm(), 1e-3);
    let mut rec = Recorder::new(
        CsvSink::create(dir.join("t.csv"), dir.join("e.csv"), &h).unwrap(),
        POLICY,
    );
    let n = count(&mut rec, &r);
    assert_eq!(n, 0, "{n} allocations over 2000 ticks and 20 flushes");
    rec.finish().unwrap();
    let mut rec = Recorder::new(McapSink::create(dir.join("r.mcap"), &h).unwrap(), POLICY);
    let n = count(&mut rec, &r);
    eprintln!("MCAP: {n} allocations over 2000 ticks (8000 messages) and 20 chunks");
    // the writer's own: its message indexes grow per chunk (some 65 allocations per chunk of
    // 100 ticks, 5 channels); one allocation per tick of the sink's own would add 2000
    assert!(
        n < 2000,
        "{n} allocations over 2000 ticks: the sink allocates per tick"
    );
    rec.finish().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}
