use armctl::arm::ArmModel;
use armctl::control::{Controller, ControllerConfig};
use armctl::signals::Measurement;
fn main() {
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let mut c = ControllerConfig::default();
    c.max_velocity = Some(vec![0.02; 6]);
    let mut ctl = Controller::new(ArmModel::vicarm(), c).unwrap();
    ctl.update(0.0, &Measurement::new(0.0, &q0, &[0.0; 6]).unwrap()).unwrap();
    let mut t = q0; for j in 0..3 { t[j] += 0.5; }
    ctl.move_to(&t, None).unwrap();
    let mut time = 0.0;
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(200_000);
    let start = std::time::Instant::now();
    let mut s = 0.0;
    for _ in 0..n {
        time += 1e-3;
        let p: [f64; 6] = core::array::from_fn(|j| ctl.reference()[j].position);
        let v: [f64; 6] = core::array::from_fn(|j| ctl.reference()[j].velocity);
        let tau = ctl.update(time, &Measurement::new(time, &p, &v).unwrap()).unwrap();
        s += tau[0];
    }
    println!("{:.1} ns per tick ({s}) state {:?}", start.elapsed().as_nanos() as f64 / n as f64, ctl.state());
}
