//! Instructions of a closed-loop simulation of the paper's arm: controller and plant, every
//! effect on, a 10 s move (for callgrind: `valgrind --tool=callgrind`).
use armctl::arm::ArmModel;
use armctl::control::{Controller, ControllerConfig};
use armctl::sim::{Plant, PlantConfig};
fn main() {
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 3).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    let c = ControllerConfig {
        max_velocity: Some(vec![0.2; 6]),
        ..Default::default()
    };
    let mut ctl = Controller::new(arm, c).unwrap();
    let ticks: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(10_000);
    let mut far = q0;
    far[0] = 1.9;
    let start = std::time::Instant::now();
    for k in 0..ticks {
        let t = plant.state().time;
        let m = plant.measure();
        let tau = ctl.update(t, &m).unwrap();
        if k == 0 {
            ctl.move_to(&far, None).unwrap();
        }
        plant.step(&tau).unwrap();
    }
    println!(
        "{ticks} ticks in {:?}; joint 0 at {:.4} rad",
        start.elapsed(),
        plant.state().position[0]
    );
}
