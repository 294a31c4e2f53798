//! `Controller::update` never touches the heap: the counting global allocator of `support/`
//! sees no allocation on this thread over a closed-loop run with a heavy payload (alarms,
//! replans, hovers), chained calls with final velocities, the stop after a move that ends
//! moving, a NaN reading (fault, fade out), recovery and more moves. The calls that queue moves
//! (`move_to`, `move_to_pose`) are outside the 1 kHz path; they may allocate only for errors.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind};
use armctl::sim::{Plant, PlantConfig};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

#[test]
fn update_does_not_allocate() {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 9).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant.set_payload(Payload::from_components(2.0, [0.0; 3], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0])).unwrap();
    let mut cfg = ControllerConfig::default();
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
    let far = [Q0[0] + 2.0 * d, Q0[1] + 2.0 * d, Q0[2] + 2.0 * d, 0.0, 0.0, 0.0];
    ctl.move_to(&mid, Some(&[0.1, 0.1, 0.1, 0.0, 0.0, 0.0])).unwrap();
    ctl.move_to(&far, Some(&[0.05, 0.05, 0.05, 0.0, 0.0, 0.0])).unwrap();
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
    assert!(events.iter().filter(|e| matches!(e.kind, EventKind::Started { .. })).count() >= 3);
}
