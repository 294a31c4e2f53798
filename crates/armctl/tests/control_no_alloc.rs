//! `Controller::update` never touches the heap: the counting global allocator of `support/`
//! sees no allocation on this thread over a closed-loop run with a heavy payload (alarms,
//! replans, hovers), chained calls with final velocities, the stop after a move that ends
//! moving, a NaN reading (fault, fade out), recovery and more moves. The calls that queue moves
//! (`move_to`, `move_to_pose`) are outside the 1 kHz path; they may allocate only for errors.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind};
use armctl::sim::{Plant, PlantConfig};

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

#[test]
fn update_does_not_allocate() {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 9).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0; 3],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = ControllerConfig::paper();
    cfg.supervisor.replan_latency = 0.02;
    let mut ctl = Controller::new(arm, cfg).unwrap();
    let mut events = Vec::with_capacity(10_000);
    let mut sink = 0.0;
    let mut counted = 0;
    let mut step = |plant: &mut Plant, ctl: &mut Controller, bad: bool| {
        let t = plant.state().time;
        let mut m = plant.measure();
        if bad {
            m.velocity[3] = f64::NAN;
        }
        let before = allocations();
        let tau = ctl.update(t, &m).unwrap();
        counted += allocations() - before;
        sink += tau[1];
        plant.step(&tau).unwrap();
    };
    step(&mut plant, &mut ctl, false);
    let d = 10f64.to_radians();
    let mid = [Q0[0] + d, Q0[1] + d, Q0[2] + d, 0.0, 0.0, 0.0];
    let far = [
        Q0[0] + 2.0 * d,
        Q0[1] + 2.0 * d,
        Q0[2] + 2.0 * d,
        0.0,
        0.0,
        0.0,
    ];
    ctl.move_to(&mid, Some(&[0.1, 0.1, 0.1, 0.0, 0.0, 0.0]))
        .unwrap();
    ctl.move_to(&far, Some(&[0.05, 0.05, 0.05, 0.0, 0.0, 0.0]))
        .unwrap();
    for _ in 0..2500 {
        step(&mut plant, &mut ctl, false);
    }
    ctl.take_events(&mut events);
    // a fault on a NaN reading, the fade-out, recovery, and a move back
    for k in 0..20 {
        step(&mut plant, &mut ctl, k < 10);
    }
    assert_eq!(ctl.state(), ControlState::Fault);
    ctl.clear_fault();
    ctl.move_to(&Q0, None).unwrap();
    for _ in 0..2000 {
        step(&mut plant, &mut ctl, false);
    }
    ctl.take_events(&mut events);
    assert!(sink.is_finite());
    assert_eq!(counted, 0, "allocations in update");
    // the run went through what it was meant to
    let has = |f: &dyn Fn(&EventKind) -> bool| events.iter().any(|e| f(&e.kind));
    assert!(has(&|k| matches!(k, EventKind::Replan { .. })));
    assert!(has(&|k| matches!(k, EventKind::Hover { .. })));
    assert!(has(&|k| matches!(k, EventKind::Stopping { .. })));
    assert!(has(&|k| matches!(k, EventKind::Fault { .. })));
    assert!(has(&|k| matches!(k, EventKind::Cleared)));
    assert!(
        events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Started { .. }))
            .count()
            >= 3
    );
}

/// A long run: 10⁵ ticks through `Controller::update` *and* `Plant::step`, both counted, over
/// cycles of chained moves (final velocities, the stop after a move that ends moving), heavy
/// and light payloads swapped and dropped between ticks (heavy ones alarm and replan, with and
/// without hovers), NaN readings every few cycles (fault, fade-out, `clear_fault`, a move home).
/// Catches an allocation that only a rare path takes: the Nth replan, a queue wrapping around
/// its ring, the event ring overwriting, a fault after many moves, a plant step with a payload
/// changed.
#[test]
fn a_long_run_through_update_and_step_allocates_nothing() {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 21).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    let mut cfg = ControllerConfig::paper();
    cfg.supervisor.replan_latency = 0.02;
    let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
    let mut events = Vec::with_capacity(1 << 18);
    let (mut counted, mut ticks, mut sink) = (0usize, 0usize, 0.0);
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut unit = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let heavy = Payload::from_components(2.5, [0.0; 3], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0]);
    let light = Payload::from_components(0.3, [0.0; 3], [1e-4, 1e-4, 1e-4, 0.0, 0.0, 0.0]);
    let mut cycle = 0;
    while ticks < 100_000 {
        // between ticks, uncounted: the payload, the moves queued, the events taken
        match cycle % 4 {
            0 | 1 => plant.set_payload(heavy).unwrap(),
            2 => plant.set_payload(light).unwrap(),
            _ => plant.drop_payload(),
        }
        if ctl.state() != ControlState::Fault {
            let mut q = Q0;
            for leg in 0..3 {
                for j in 0..3 {
                    q[j] = Q0[j] + 0.35 * (2.0 * unit() - 1.0);
                }
                let v = [0.08 * (2.0 * unit() - 1.0), 0.0, 0.0, 0.0, 0.0, 0.0];
                // the first call of the run has no reading yet: NotStarted, nothing queued
                // odd cycles end moving too: the controller brakes to rest (a Stopping)
                let _ = ctl.move_to(&q, (leg < 2 || cycle % 2 == 1).then_some(&v[..]));
            }
        }
        for k in 0..2500 {
            let t = plant.state().time;
            let mut m = plant.measure();
            if cycle % 5 == 3 && (1200..1210).contains(&k) {
                m.velocity[2] = f64::NAN;
            }
            let before = allocations();
            let tau = ctl.update(t, &m).unwrap();
            plant.step(&tau).unwrap();
            counted += allocations() - before;
            sink += tau[1];
            ticks += 1;
            if k == 1220 && ctl.state() == ControlState::Fault {
                ctl.clear_fault();
                let _ = ctl.move_to(&Q0, None);
            }
        }
        ctl.take_events(&mut events);
        cycle += 1;
    }
    assert!(sink.is_finite());
    assert_eq!(
        counted, 0,
        "allocations in update + step over {ticks} ticks"
    );
    // the run went through what it was meant to, many times over
    let count = |f: &dyn Fn(&EventKind) -> bool| events.iter().filter(|e| f(&e.kind)).count();
    let replans = count(&|k| matches!(k, EventKind::Replan { .. }));
    let faults = count(&|k| matches!(k, EventKind::Fault { .. }));
    let starts = count(&|k| matches!(k, EventKind::Started { .. }));
    eprintln!("{ticks} ticks, {cycle} cycles: {starts} moves started, {replans} replans, {faults} faults, no allocation");
    assert!(ticks >= 100_000);
    assert!(replans >= 10, "{replans} replans");
    assert!(count(&|k| matches!(k, EventKind::Hover { .. })) >= 10);
    assert!(
        faults >= 5 && count(&|k| matches!(k, EventKind::Cleared)) >= 5,
        "{faults} faults"
    );
    assert!(count(&|k| matches!(k, EventKind::Stopping { .. })) >= 5);
    assert!(starts >= 60, "{starts} moves started");
    assert_eq!(ctl.events_lost(), 0);
}
