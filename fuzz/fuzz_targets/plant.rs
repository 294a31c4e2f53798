//! Arbitrary torque commands (NaN and infinities included) into the full plant: each step either
//! refuses with a typed error, leaving the state as it was, or leaves a finite state.
#![no_main]

use armctl::arm::ArmModel;
use armctl::sim::{Plant, PlantConfig};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Ok(mut plant) = Plant::new(ArmModel::puma560(), PlantConfig::default(), 3) else { return };
    plant.set_brakes(false);
    for chunk in bytes.chunks_exact(48).take(200) {
        let mut torque = [0.0; 6];
        for (j, b) in chunk.chunks_exact(8).enumerate() {
            torque[j] = f64::from_le_bytes(b.try_into().unwrap());
        }
        let before = plant.state().clone();
        match plant.step(&torque) {
            Ok(()) => {
                let s = plant.state();
                assert!(s.q[..6].iter().chain(&s.qd[..6]).all(|x| x.is_finite()), "non-finite state");
            }
            Err(_) => assert_eq!(&before.q[..6], &plant.state().q[..6], "an error changed the state"),
        }
    }
});
