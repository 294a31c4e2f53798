use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig, EventKind};
use armctl::experiment::{run, Move, RunOptions};
use armctl::sim::{Plant, PlantConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mass: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(2.0);
    let sup: bool = args.get(2).map(|s| s != "nosup").unwrap_or(true);
    let arm = ArmModel::vicarm();
    let mut pc = PlantConfig::default();
    if args.iter().any(|a| a == "water") {
        pc.medium = Some(armctl::sim::WaterTank { min: [-2.0, -2.0, -2.0], max: [2.0, 2.0, 2.0], linear_drag: 5.0, quadratic_drag: 20.0 });
    }
    let seed: u64 = args.iter().find_map(|a| a.strip_prefix("seed=")).map(|s| s.parse().unwrap()).unwrap_or(7);
    let mut plant = Plant::new(arm.clone(), pc, seed).unwrap();
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    plant.reset(&q0, &[0.0; 6]).unwrap();
    plant.set_payload(Payload::from_components(mass, [0.0, 0.0, 0.0], [4e-4 * mass, 4e-4 * mass, 4e-4 * mass, 0.0, 0.0, 0.0])).unwrap();
    let _ = plant.reset(&q0, &[0.0; 6]);
    let mut cfg = ControllerConfig::default();
    cfg.supervisor.enabled = sup;
    if args.iter().any(|a| a == "strict") { cfg.servo.integral = armctl::control::IntegralMode::Strict; }
    if args.iter().any(|a| a == "enc") { cfg.servo.velocity = armctl::control::VelocitySource::EncoderDifference; }
    let mut ctl = Controller::new(arm, cfg).unwrap();
    let d = 10f64.to_radians();
    let mut target = [q0[0] + d, q0[1] + d, q0[2] + d, 0.0, 0.0, 0.0];
    if args.iter().any(|a| a == "set0") { target = [-0.2240178856508127, 0.40394601111634776, -0.5193278919784975, 0.0, 0.0, 0.0]; }
    let r = run(&mut plant, &mut ctl, &[Move::to(&target)], &RunOptions { max_duration: 4.0, settle: Some(0.5) }).unwrap();
    println!("vmax {:?}\namax {:?}", ctl.max_velocity(), ctl.max_acceleration());
    for e in &r.events {
        match e.kind {
            EventKind::Arrival { .. } => {}
            k => println!("{:8.4} {:?}", e.time, k),
        }
    }
    let mut maxe = [0.0f64; 6];
    for t in &r.ticks { for j in 0..6 { maxe[j] = maxe[j].max(t.integrated_error[j].abs()); } }
    let last = r.ticks.last().unwrap();
    println!("duration {:.3} s, max |E1| {:?}", last.time, maxe);
    for j in 0..6 {
        println!("j{j}: final motor err {:.2e} link err {:.2e} vel {:.2e}", target[j]-last.motor_position[j], target[j]-last.link_position[j], last.motor_velocity[j]);
    }
    // settle time per joint: first time after which motor err < 1e-3 forever
    for j in 0..6 {
        let mut ts = None;
        for t in r.ticks.iter().rev() { if (target[j]-t.motor_position[j]).abs() > 1e-3 || t.motor_velocity[j].abs() > 0.01 { break; } ts = Some(t.time); }
        println!("j{j} settled at {:?}", ts);
    }
    {
        use std::io::Write;
        let mut f = std::fs::File::create("/work/scratch/run.csv").unwrap();
        writeln!(f, "t,state,j,ref_p,ref_v,ref_a,mp,mv,lp,lv,e1,u,drive").unwrap();
        for t in &r.ticks { for j in 0..6 { writeln!(f, "{},{:?},{},{},{},{},{},{},{},{},{},{},{}", t.time, t.state, j, t.reference[j].position, t.reference[j].velocity, t.reference[j].acceleration, t.motor_position[j], t.measured_velocity[j], t.link_position[j], t.link_velocity[j], t.integrated_error[j], t.command[j], t.drive_torque[j]).unwrap(); } }
    }
    let mut maxstep = 0.0f64;
    for w in r.ticks.windows(2) { for j in 0..6 { maxstep = maxstep.max((w[1].command[j]-w[0].command[j]).abs()); } }
    println!("max command step {maxstep:.3}");
}
