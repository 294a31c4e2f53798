//! Any numbers at all — NaN, infinities, subnormals, huge and tiny — into the planner: it must
//! either refuse with a typed error or return a plan whose samples are finite and which ends
//! where it was asked to (or, for a relaxed joint, at the position with the velocity it says).
#![no_main]

use armctl::plan::{plan, PlanOptions, Problem, Shape, Synchronization};
use libfuzzer_sys::fuzz_target;

const N: usize = 3;

fn take(data: &mut &[u8]) -> f64 {
    if data.len() < 8 {
        return 0.0;
    }
    let (head, tail) = data.split_at(8);
    *data = tail;
    f64::from_le_bytes(head.try_into().unwrap())
}

fuzz_target!(|bytes: &[u8]| {
    if bytes.is_empty() {
        return;
    }
    let flags = bytes[0];
    let mut data = &bytes[1..];
    let mut arr = || {
        let mut a = [0.0; N];
        for x in &mut a {
            *x = take(&mut data);
        }
        a
    };
    let mut p = Problem {
        position: arr(),
        velocity: arr(),
        target_position: arr(),
        target_velocity: arr(),
        max_velocity: arr(),
        max_acceleration: arr(),
        min_position: [f64::NEG_INFINITY; N],
        max_position: [f64::INFINITY; N],
    };
    if flags & 4 != 0 {
        p.min_position = arr();
        p.max_position = arr();
    }
    let options = PlanOptions {
        synchronization: if flags & 1 == 0 { Synchronization::Paper } else { Synchronization::Exact },
        shape: if flags & 2 == 0 { Shape::Spread } else { Shape::Trapezoid },
        reject_illogical: flags & 8 == 0,
        forbid_overspeed: flags & 16 != 0,
        ..PlanOptions::default()
    };
    let Ok(tr) = plan(&p, &options) else { return };
    let d = tr.duration();
    assert!(d.is_finite() && d >= 0.0, "duration {d}");
    for k in 0..=8 {
        let t = d * (k as f64 / 8.0);
        for s in tr.at(t) {
            assert!(s.position.is_finite() && s.velocity.is_finite() && s.acceleration.is_finite(), "sample at {t}: {s:?}");
        }
    }
    for j in 0..N {
        // where the segments, integrated from the start with only their accelerations and start
        // times, end (`at(d)` would return the stored target)
        let segs = tr.profile(j).segments();
        let (mut pos, mut vel) = (p.position[j], p.velocity[j]);
        for (k, s) in segs.iter().enumerate() {
            let end = segs.get(k + 1).map_or(d, |n| n.start_time).min(d);
            let dt = (end - s.start_time).max(0.0);
            pos += dt * (vel + 0.5 * s.acceleration * dt);
            vel += s.acceleration * dt;
        }
        let scale = 1.0 + p.position[j].abs().max(p.target_position[j].abs()) + p.max_velocity[j].abs() * d;
        assert!((pos - p.target_position[j]).abs() <= 1e-6 * scale, "joint {j} ends at {pos} not {}", p.target_position[j]);
        // plus what f64 time near the end costs at the acceleration limit
        let vtol = 1e-6 * (1.0 + p.max_velocity[j].abs() + p.velocity[j].abs()) + 8.0 * f64::EPSILON * d * p.max_acceleration[j].abs();
        assert!((vel - tr.final_velocity()[j]).abs() <= vtol, "joint {j} ends at {vel} rad/s");
    }
});
