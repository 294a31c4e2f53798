//! `Plant::step`, `Plant::measure`, `Plant::snapshot` and `Plant::restore` never touch the heap:
//! the counting global allocator of `support/` sees no allocation on this thread while a plant
//! with every effect on runs.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, WaterTank};

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

#[test]
fn step_and_measure_do_not_allocate() {
    let mut model = ArmModel::puma560();
    model.set_backlash(0.003).unwrap();
    model
        .set_payload(Payload::from_components(
            5.0,
            [0.0, 0.0, 0.05],
            [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = PlantConfig::default();
    cfg.sensors.delay_ticks = 2;
    cfg.medium = Some(WaterTank {
        min: [-2.0, -2.0, 0.0],
        max: [2.0, 2.0, 1.5],
        linear_drag: 5.0,
        quadratic_drag: 1.0,
    });
    let mut plant = Plant::new(model, cfg, 3).unwrap();
    let mut saved = plant.snapshot();
    let mut sink = 0.0;
    let before = allocations();
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let cmd = [30.0 * t.sin(), 60.0, -20.0 * t.cos(), 2.0, -2.0, 1.0];
        plant.step(&cmd).unwrap();
        let m = plant.measure();
        sink += m.position[1] + m.velocity[2] + plant.state().position[0];
        if k == 1500 {
            plant.set_brakes(true);
        }
        if k == 1600 {
            plant.set_brakes(false);
            plant.drop_payload();
        }
        // Snapshots and restores (with the payload to put back) do not allocate either.
        if k == 1000 {
            saved = plant.snapshot();
        }
        if k == 2000 {
            plant.restore(&saved).unwrap();
        }
    }
    // The error paths do not allocate either.
    assert!(plant.step(&[f64::NAN; 6]).is_err());
    assert!(plant.step(&[0.0; 5]).is_err());
    let after = allocations();
    assert!(sink.is_finite());
    assert_eq!(
        after - before,
        0,
        "step/measure allocated {} times",
        after - before
    );
}
