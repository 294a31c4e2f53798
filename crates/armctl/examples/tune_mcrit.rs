use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::oracle::{critical_payload, drive_can_deliver, required_torque};
use armctl::signals::Measurement;
use armctl::sim::PlantConfig;
use nalgebra::{Matrix3, Vector3};
fn main() {
    let arm = ArmModel::vicarm();
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let shape = Payload { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::identity() * 4e-4 };
    let mut c = Controller::new(arm.clone(), ControllerConfig::default()).unwrap();
    c.update(0.0, &Measurement::new(0.0, &q0, &[0.0; 6]).unwrap()).unwrap();
    let target = [0.221780922456735, 0.4940066631498522, -0.2757780611058952, 0.0, 0.0, 0.0];
    let plan = c.move_to(&target, None).unwrap().trajectory;
    let pc = PlantConfig::default();
    let mc = critical_payload(&arm, &pc, &plan, &shape, 100.0, 1e-3).unwrap();
    println!("T {:.3} m_crit {mc:.3}", plan.duration());
    let mut a = arm.clone();
    a.set_payload(Payload { mass: 2.5 * mc, com: shape.com, inertia: shape.inertia * 2.5 * mc }).unwrap();
    let mut st = [armctl::plan::JointState::default(); 6];
    let mut tau = [0.0; 6];
    for k in (0..=(plan.duration() / 1e-3) as usize).step_by(20) {
        let t = k as f64 * 1e-3;
        plan.at_into(t, &mut st);
        let q: Vec<f64> = st.iter().map(|s| s.position).collect();
        let qd: Vec<f64> = st.iter().map(|s| s.velocity).collect();
        let qdd: Vec<f64> = st.iter().map(|s| s.acceleration).collect();
        required_torque(&a, &pc, &q, &qd, &qdd, &mut tau).unwrap();
        let bad: Vec<usize> = (0..6).filter(|&j| !drive_can_deliver(&a, &pc, j, tau[j], qd[j])).collect();
        if false { println!("t {t:.3} qd {:?} qdd {:?} tau {:?} bad {bad:?}", qd.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>(), qdd.iter().map(|x| format!("{x:.1}")).collect::<Vec<_>>(), tau.iter().map(|x| format!("{x:.1}")).collect::<Vec<_>>()); }
    }
    // the plant, fixed plan
    let mut plant = armctl::sim::Plant::new(arm.clone(), pc, 3).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    plant.set_payload(Payload { mass: 2.5 * mc, com: shape.com, inertia: shape.inertia * 2.5 * mc }).unwrap();
    println!("plant payload {:?}", plant.model().payload().mass);
    let mut cfg = ControllerConfig::default();
    cfg.supervisor.enabled = false;
    let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
    let r = armctl::experiment::run(&mut plant, &mut ctl, &[armctl::experiment::Move::to(&target)], &armctl::experiment::RunOptions { max_duration: 1.0, settle: None }).unwrap();
    for t in r.ticks.iter().step_by(20).take(30) {
        println!("{:.3} ref {:.4} mp {:.4} mv {:.3} u {:.2} drv {:.2} e1 {:.5}", t.time, t.reference[1].position, t.motor_position[1], t.motor_velocity[1], t.command[1], t.drive_torque[1], t.integrated_error[1]);
    }
}
