//! The hot path's bounds (issue 10, item 5): the worst tick over 10⁷ randomized ticks of the
//! closed loop, next to the median and the tail. Each tick is one `Controller::update` and one
//! `Plant::step` (the VIC-ARM, every effect of the plant on), timed together with `Instant`.
//! Episodes of 1.5–5 s, seeded: a payload of 0–3 kg (heavy ones sound alarms and replan every
//! joint), tachometer noise of 0–30 %, replan latency 0 or 20 ms, two or three chained moves to
//! random targets with final velocities, and in some episodes the payload dropped mid-move or a
//! NaN reading (a fault, its fade-out, `clear_fault` and a move home). Everything that
//! allocates (episode set-up, events taken) happens between timed ticks.
//!
//! The episodes run three times, identically (the same seed gives the same bits: checked); a
//! tick slow in every pass is slow in the code, one slow in a single pass was preempted. Prints
//! two tables, the first pass as measured and each tick's fastest pass: all ticks, and those that switched the reference (a new move, a replan, a
//! hover's end, a fault) apart from the rest, each with median, p99, p99.9, p99.99 and max, and
//! the ten slowest ticks with what they were doing. `cargo bench -p armctl --bench tick_worst
//! [-- TICKS]` (default 10⁷). On a shared machine the max includes the operating system's
//! preemptions: read the percentiles for the code, the max for the machine.

// joint loops index parallel arrays
#![allow(clippy::needless_range_loop)]

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, Event, EventKind};
use armctl::sim::{Plant, PlantConfig};
use std::hint::black_box;
use std::time::Instant;

/// SplitMix64, seeded: the episodes are the same on every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// What a tick did, for the table of the slowest.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Ordinary,
    Switch,
    Replan,
    Fault,
}

fn percentile(sorted: &[u32], p: f64) -> u32 {
    if sorted.is_empty() {
        return 0;
    }
    let k = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[k]
}

fn row(name: &str, mut v: Vec<u32>) {
    v.sort_unstable();
    let us = |x: u32| x as f64 / 1e3;
    println!(
        "| {name} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |",
        v.len(),
        us(percentile(&v, 50.0)),
        us(percentile(&v, 99.0)),
        us(percentile(&v, 99.9)),
        us(percentile(&v, 99.99)),
        us(*v.last().unwrap_or(&0))
    );
}

/// What one pass of the episodes measured.
struct Pass {
    times: Vec<u32>,
    kinds: Vec<Kind>,
    /// Each tick's index in its episode (0: the controller's first).
    at: Vec<u32>,
    summary: String,
    sink: f64,
}

/// One pass of `ticks` ticks from the fixed seed.
fn run(ticks: usize) -> Pass {
    let arm = ArmModel::vicarm();
    let noise = [0.0, 0.1, 0.2, 0.3];
    let plants: Vec<Plant> = noise
        .iter()
        .enumerate()
        .map(|(k, &nz)| {
            let mut c = PlantConfig::default();
            c.sensors.velocity_noise = nz;
            Plant::new(arm.clone(), c, 100 + k as u64).unwrap()
        })
        .collect();
    let mut rng = Rng(20261215);
    let mut times: Vec<u32> = Vec::with_capacity(ticks);
    let mut kinds: Vec<Kind> = Vec::with_capacity(ticks);
    let mut at: Vec<u32> = Vec::with_capacity(ticks);
    let mut events: Vec<Event> = Vec::with_capacity(1 << 16);
    let (mut replans, mut faults, mut episodes, mut moves) = (0usize, 0usize, 0usize, 0usize);
    let mut sink = 0.0;
    let wall = Instant::now();
    while times.len() < ticks {
        episodes += 1;
        // the episode: a plant (noise level), its start, payload, controller
        let mut plant = plants[(rng.next() % 4) as usize].clone();
        let mut start = Q0;
        for j in 0..3 {
            start[j] += rng.range(-0.2, 0.2);
        }
        plant.reset(&start, &[0.0; 6]).unwrap();
        let mass = rng.range(0.0, 3.0);
        plant
            .set_payload(Payload::from_components(
                mass,
                [0.0, 0.0, 0.05],
                [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
            ))
            .unwrap();
        let mut cfg = ControllerConfig::paper();
        cfg.supervisor.replan_latency = if rng.next().is_multiple_of(2) {
            0.0
        } else {
            0.02
        };
        let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
        let length = (rng.range(1.5, 5.0) * 1000.0) as usize;
        let drop_at = if rng.next().is_multiple_of(5) {
            Some((rng.range(0.2, 0.8) * length as f64) as usize)
        } else {
            None
        };
        let nan_at = if rng.next().is_multiple_of(10) {
            Some((rng.range(0.2, 0.6) * length as f64) as usize)
        } else {
            None
        };
        let legs = 2 + (rng.next() % 2) as usize;
        for k in 0..length {
            if times.len() == ticks {
                break;
            }
            // between ticks: the calls that queue moves, plant changes, the events taken
            if k == 1 {
                let mut q = start;
                for leg in 0..legs {
                    for j in 0..3 {
                        q[j] = (q[j] + rng.range(-0.35, 0.35)).clamp(Q0[j] - 0.5, Q0[j] + 0.5);
                    }
                    let v: Option<Vec<f64>> = (leg + 1 < legs && rng.next().is_multiple_of(2))
                        .then(|| {
                            (0..6)
                                .map(|j| if j < 3 { rng.range(-0.05, 0.05) } else { 0.0 })
                                .collect()
                        });
                    if ctl.move_to(&q, v.as_deref()).is_ok() {
                        moves += 1;
                    }
                }
            }
            if Some(k) == drop_at {
                plant.drop_payload();
            }
            if let Some(n) = nan_at {
                if k == n + 12 && ctl.state() == ControlState::Fault {
                    ctl.clear_fault();
                    let _ = ctl.move_to(&start, None);
                }
            }
            if k % 256 == 255 {
                ctl.take_events(&mut events);
                events.clear();
            }
            let t = plant.state().time;
            let mut m = plant.measure();
            if nan_at.is_some_and(|n| (n..n + 10).contains(&k)) {
                m.velocity[2] = f64::NAN;
            }
            let before = ctl.state();
            // the timed tick
            let t0 = Instant::now();
            let tau = ctl.update(t, &m).unwrap();
            let stepped = plant.step(&tau);
            let dt = t0.elapsed();
            stepped.unwrap();
            sink += tau[1];
            let kind = if ctl.state() == ControlState::Fault && before != ControlState::Fault {
                faults += 1;
                Kind::Fault
            } else if ctl.switched()
                && ctl
                    .events()
                    .any(|e| e.time == t && matches!(e.kind, EventKind::Replan { .. }))
            {
                replans += 1;
                Kind::Replan
            } else if ctl.switched() {
                Kind::Switch
            } else {
                Kind::Ordinary
            };
            times.push(dt.as_nanos().min(u32::MAX as u128) as u32);
            kinds.push(kind);
            at.push(k as u32);
        }
    }
    black_box(sink);
    let secs = wall.elapsed().as_secs_f64();
    let summary = format!("{} ticks in {episodes} episodes ({moves} moves, {replans} replanning ticks, {faults} faults), {secs:.1} s of wall time", times.len());
    Pass {
        times,
        kinds,
        at,
        summary,
        sink,
    }
}

fn table(title: &str, times: &[u32], kinds: &[Kind], at: &[u32]) {
    println!("{title}");
    println!();
    println!("| ticks (update + step) | count | median (µs) | p99 (µs) | p99.9 (µs) | p99.99 (µs) | max (µs) |");
    println!("|---|---|---|---|---|---|---|");
    row("all", times.to_vec());
    for (name, k) in [
        ("ordinary (no switch)", Kind::Ordinary),
        ("switch: a move starts or ends, a hover ends", Kind::Switch),
        (
            "replan: alarm, fits, easing, replan of 6 joints",
            Kind::Replan,
        ),
        ("fault (a NaN reading)", Kind::Fault),
    ] {
        row(
            name,
            times
                .iter()
                .zip(kinds)
                .filter(|(_, &kk)| kk == k)
                .map(|(&t, _)| t)
                .collect(),
        );
    }
    let mut idx: Vec<usize> = (0..times.len()).collect();
    idx.sort_unstable_by_key(|&i| std::cmp::Reverse(times[i]));
    println!();
    println!(
        "The ten slowest: {}",
        idx.iter()
            .take(10)
            .map(|&i| format!(
                "{:.1} µs ({:?}, tick {i}, {} of its episode)",
                times[i] as f64 / 1e3,
                kinds[i],
                at[i]
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!();
}

fn main() {
    // `cargo bench` passes --bench; without it (`cargo test --benches`, as `make test` runs it)
    // this is a test of the bench itself: a few thousand ticks, not ten million
    let bench = std::env::args().any(|a| a == "--bench");
    let ticks: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(if bench { 10_000_000 } else { 5_000 });
    // three identical passes (same seed, same bits): a tick slow in every pass is slow in the
    // code; one slow in a single pass was preempted
    let passes: Vec<Pass> = (0..3).map(|_| run(ticks)).collect();
    let a = &passes[0];
    for (k, b) in passes.iter().enumerate().skip(1) {
        assert_eq!(
            a.sink.to_bits(),
            b.sink.to_bits(),
            "pass {k} differs: not deterministic"
        );
        assert_eq!(a.kinds, b.kinds, "pass {k} differs: not deterministic");
    }
    for (k, p) in passes.iter().enumerate() {
        println!("pass {}: {}", k + 1, p.summary);
    }
    println!();
    table(
        "First pass, as measured (the max includes the machine's preemptions):",
        &a.times,
        &a.kinds,
        &a.at,
    );
    let fastest: Vec<u32> = (0..a.times.len())
        .map(|i| passes.iter().map(|p| p.times[i]).min().unwrap_or(0))
        .collect();
    table("Each tick's fastest of the three passes (a preemption seldom hits the same tick in all three):", &fastest, &a.kinds, &a.at);
}
