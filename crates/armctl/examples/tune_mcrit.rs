use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::oracle::{critical_payload, is_feasible};
use armctl::signals::Measurement;
use armctl::sim::PlantConfig;
use nalgebra::{Matrix3, Vector3};
fn main() {
    let arm = ArmModel::vicarm();
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let shape = Payload { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::identity() * 4e-4 };
    for (d0, d1, d2) in [(10.0, 10.0, 10.0), (10.0, -10.0, 10.0), (-10.0, 10.0, -10.0), (10.0, -10.0, -10.0), (0.0, 10.0, 0.0), (0.0, -10.0, 0.0), (0.0, 0.0, 10.0), (0.0,0.0,-10.0)] {
        let mut c = Controller::new(arm.clone(), ControllerConfig::default()).unwrap();
        c.update(0.0, &Measurement::new(0.0, &q0, &[0.0; 6]).unwrap()).unwrap();
        let mut t = q0; t[0] += f64::to_radians(d0); t[1] += f64::to_radians(d1); t[2] += f64::to_radians(d2);
        let plan = c.move_to(&t, None).unwrap().trajectory;
        let pc = PlantConfig::default();
        let mc = critical_payload(&arm, &pc, &plan, &shape, 100.0, 1e-3).unwrap();
        // static: largest payload held along the path at k = 1000
        let mut lo = 0.0; let mut hi = 100.0;
        for _ in 0..40 { let mid = 0.5*(lo+hi); let mut m = arm.clone(); m.set_payload(Payload{mass: mid, com: shape.com, inertia: shape.inertia*mid}).unwrap(); if is_feasible(&m, &pc, &plan, 1000.0, 1e-2) { lo = mid } else { hi = mid } }
        println!("move ({d0},{d1},{d2}) T={:.3} m_crit={mc:.3} m_static={lo:.3} ratio={:.2}", plan.duration(), lo/mc);
    }
    println!("amax {:?}", c_amax());
}
fn c_amax() -> Vec<f64> { let arm = ArmModel::vicarm(); let mut c = Controller::new(arm, ControllerConfig::default()).unwrap(); c.update(0.0, &Measurement::new(0.0, &[0.0, 0.3, -0.4, 0.0, 0.0, 0.0], &[0.0; 6]).unwrap()).unwrap(); c.max_acceleration().to_vec() }
