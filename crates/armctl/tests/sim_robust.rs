//! Whatever it is commanded, the plant never panics and never holds a non-finite state.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, WaterTank};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_commands_keep_the_state_finite(
        seed in any::<u64>(),
        backlash in prop_oneof![Just(0.0), 1e-4..0.02f64],
        payload in 0.0..20.0f64,
        scale in prop_oneof![Just(1.0), Just(1e3), Just(1e12)],
        torques in proptest::collection::vec(proptest::array::uniform6(-1.0..1.0f64), 50),
        tank in any::<bool>(),
    ) {
        let mut model = ArmModel::puma560();
        model.set_backlash(backlash).unwrap();
        model.set_payload(Payload::from_components(payload, [0.0, 0.0, 0.05], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0])).unwrap();
        let mut cfg = PlantConfig::default();
        if tank {
            cfg.medium = Some(WaterTank { min: [-1.0, -1.0, 0.0], max: [1.0, 1.0, 1.0], linear_drag: 20.0, quadratic_drag: 5.0 });
        }
        let mut plant = Plant::new(model, cfg, seed).unwrap();
        for t in &torques {
            for _ in 0..4 {
                let cmd: Vec<f64> = t.iter().map(|x| x * scale).collect();
                let before = *plant.state();
                match plant.step(&cmd) {
                    Ok(()) => {}
                    Err(_) => prop_assert_eq!(*plant.state(), before),
                }
                let s = plant.state();
                prop_assert!(s.position.iter().chain(&s.velocity).chain(&s.motor_position).chain(&s.motor_velocity).all(|x| x.is_finite()));
                let m = plant.measure();
                prop_assert!(m.position.iter().chain(m.velocity.iter()).all(|x| x.is_finite()));
            }
        }
    }
}
