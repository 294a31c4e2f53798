use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::metrics::{evaluate, Tolerance};
use armctl::experiment::oracle::{critical_payload, oracle_time_scale};
use armctl::experiment::{run, Move, RunOptions};
use armctl::signals::Measurement;
use armctl::sim::{Plant, PlantConfig, SensorSide, WaterTank};
use nalgebra::{Matrix3, Vector3};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).cloned().unwrap_or("sup".into());
    let water = args.get(2).map(|s| s == "water").unwrap_or(false);
    let arm = ArmModel::vicarm();
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let d = 10f64.to_radians();
    let target = [q0[0] + d, q0[1] + d, q0[2] + d, 0.0, 0.0, 0.0];
    let mut cfg_plant = PlantConfig::default();
    if water {
        cfg_plant.medium = Some(WaterTank { min: [-2.0, -2.0, -2.0], max: [2.0, 2.0, 2.0], linear_drag: 5.0, quadratic_drag: 20.0 });
    }
    let shape = Payload { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::identity() * 4e-4 };
    // nominal plan
    let mut probe = Controller::new(arm.clone(), ControllerConfig::default()).unwrap();
    probe.update(0.0, &Measurement::new(0.0, &q0, &[0.0; 6]).unwrap()).unwrap();
    let nominal = probe.move_to(&target, None).unwrap().trajectory;
    let mcrit = critical_payload(&arm, &cfg_plant, &nominal, &shape, 100.0, 1e-3).unwrap();
    println!("m_crit = {mcrit:.3} kg, nominal T = {:.3}", nominal.duration());
    println!("lambda  done  t_done  oracle  ratio  spread  final  link  worst  over  alarms replans swstep ordstep");
    for lambda in [0.0, 0.5, 0.9, 1.2, 1.5, 2.0, 2.5, 3.0] {
        let m = lambda * mcrit;
        let mut true_arm = arm.clone();
        true_arm.set_payload(Payload { mass: m, com: shape.com, inertia: shape.inertia * m }).unwrap();
        let k = oracle_time_scale(&true_arm, &cfg_plant, &nominal, 1e-3);
        let mut plant = Plant::new(arm.clone(), cfg_plant, 7).unwrap();
        plant.reset(&q0, &[0.0; 6]).unwrap();
        plant.set_payload(Payload { mass: m, com: shape.com, inertia: shape.inertia * m }).unwrap();
        let mut cfg = ControllerConfig::default();
        cfg.supervisor.enabled = mode != "nosup";
        if mode == "grav" { cfg.servo.feedforward.gravity = true; }
        if args.iter().any(|a| a == "strict") { cfg.servo.integral = armctl::control::IntegralMode::Strict; }
        for a in &args { if let Some(h) = a.strip_prefix("h=") { cfg.servo.integral = armctl::control::IntegralMode::Averaged { horizon: h.parse().unwrap() }; } }
        if args.iter().any(|a| a == "enc") { cfg.servo.velocity = armctl::control::VelocitySource::EncoderDifference; }
        let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
        let r = run(&mut plant, &mut ctl, &[Move::to(&target)], &RunOptions { max_duration: 6.0, settle: Some(0.5) }).unwrap();
        let o = evaluate(&r, &q0, &target, SensorSide::Motor, &Tolerance::default());
        let oracle_t = k.map(|k| k * nominal.duration());
        println!("{lambda:5.2} {:>5} {:7.3} {:7.3} {:6.3} {:7.4} {:.1e} {:.1e} {:.1e} {:.1e} {:4} {:4} {:6.2} {:6.2}",
            o.completed, o.completion_time.unwrap_or(f64::NAN), oracle_t.unwrap_or(f64::NAN),
            o.completion_time.unwrap_or(f64::NAN) / oracle_t.unwrap_or(f64::NAN), o.arrival_spread.unwrap_or(f64::NAN),
            o.final_error, o.final_link_error, o.worst_tracking_error, o.overshoot, o.alarms, o.replans, o.largest_switch_step, o.largest_ordinary_step);
    }
}
