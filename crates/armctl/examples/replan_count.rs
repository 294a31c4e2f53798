use armctl::arm::ArmModel;
use armctl::control::{Controller, ControllerConfig};
use armctl::signals::Measurement;
fn main() {
    let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let mut c = Controller::new(ArmModel::vicarm(), ControllerConfig::default()).unwrap();
    c.update(0.0, &Measurement::new(0.0, &q0, &[0.0; 6]).unwrap()).unwrap();
    let mut t = q0; for j in 0..3 { t[j] += 0.17; }
    c.move_to(&t, None).unwrap();
    let mut time = 0.0;
    for _ in 0..50 {
        time += 1e-3;
        let p: Vec<f64> = c.reference().iter().map(|r| r.position).collect();
        let v: Vec<f64> = c.reference().iter().map(|r| r.velocity).collect();
        c.update(time, &Measurement::new(time, &p, &v).unwrap()).unwrap();
    }
    let ta = time + 1e-3;
    let mut p: [f64; 6] = core::array::from_fn(|j| c.reference()[j].position);
    let v: [f64; 6] = core::array::from_fn(|j| c.reference()[j].velocity);
    p[1] -= 0.012;
    let m = Measurement::new(ta, &p, &v).unwrap();
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(2000);
    let mut total = std::time::Duration::ZERO;
    let mut s = 0.0;
    for _ in 0..n {
        let mut k = c.clone();
        let st = std::time::Instant::now();
        let tau = k.update(ta, &m).unwrap();
        total += st.elapsed();
        s += tau[1];
    }
    println!("{:.0} ns per replan tick ({s})", total.as_nanos() as f64 / n as f64);
}
