//! The state observer the paper named as further work ("fancier signal processing methods (such
//! as Kalman filtering) to separate the noise from the signal"): per joint, an extended-state
//! observer that fuses the encoder, the tachometer and the commanded torque through the nominal
//! model.
//!
//! # The model it runs
//!
//! For the arm, with `M` its nominal mass matrix at the measured pose (armature on the diagonal,
//! kg·m²), `u` the torques sent over the last period (N·m), and `(q̈_d, τ_ff)` the planned
//! accelerations (rad/s²) and the torques the nominal model says that plan needs (N·m), each
//! joint runs
//!
//! ```text
//! ṗ = v
//! v̇ = a + w        a = q̈_d + M⁻¹·(u − τ_ff)   (the controller computes a, the whole arm's)
//! ẇ = 0            (w: the acceleration the nominal model does not explain; a slow load)
//! ```
//!
//! `w` lumps together what the controller was not told: a payload, friction, armature, a medium.
//! The **load torques** the servo compensates are `τ_load = −M·w` (N·m): what the drives must add
//! to what the model asked for. The acceleration through the whole `M⁻¹`, and the load back
//! through the whole `M`, keep the joints' coupling in the model: an observer per joint on the
//! diagonal alone would read the other joints' reactions as its own load, and on an arm with
//! strong coupling (a wrist beside a heavy elbow) its compensation feeds that back as a
//! cross-coupled loop that goes unstable.
//!
//! # The corrections
//!
//! Each tick the encoder's innovation `e = p_meas − p̂` corrects the three states with the gains
//! `3ω_o, 3ω_o², ω_o³` — a triple pole at `−ω_o`, `ω_o` the [`ObserverOptions::bandwidth`]
//! (rad/s) — and the tachometer pulls the velocity with the gain
//! [`ObserverOptions::tachometer_gain`] (1/s).
//!
//! The **velocity** the D term reads comes from a second, kinematic observer of the same form
//! (position, velocity, acceleration; no model, its triple pole at
//! [`ObserverOptions::velocity_bandwidth`]): an inertia the model has wrong (unmodelled
//! armature) bends the model-based estimate, and a D term on it leaves a light wrist's loop
//! with too little damping; the kinematic estimate does not depend on the model. The encoder's
//! noise is a quantisation of a fraction of a milliradian, the tachometer's a fraction of the
//! speed (20 % on the paper's arm): weighting the encoder heavily and the tachometer lightly
//! gives a velocity whose noise is a few per cent of the tachometer's, which is what lets the D
//! term act on it without sending the tachometer's noise to the motors as chatter.
//!
//! # Why these defaults
//!
//! Load estimate at `ω_o = 20 rad/s` (settling in about 0.3 s) and **not added to the command**
//! (`compensation = 0`): on published arms in MuJoCo with armature the model does not have,
//! adding the estimate made the hold oscillate at every bandwidth tried (20–150 rad/s), since
//! the estimate then also carries the unmodelled inertia's reaction and feeds it back with the
//! observer's lag (BENCHMARKS.md). The estimate serves the supervisor, which predicts from it
//! whether the rest of the plan fits the drives. Velocity at 200 rad/s (`ω·dt` = 0.2 at 1 kHz,
//! inside the explicit update's limit of 0.25), tachometer gain 15 s⁻¹: a tachometer that is
//! right corrects a coarse encoder within a few tens of milliseconds while passing under a
//! tenth of its noise. The velocity's lag is the D term's: the torque-scaled gains put a stiff
//! joint's velocity loop near 3ω ≈ 150 rad/s, and a linearised model of the sampled loop (the
//! plant, this estimator, the servo) has the Panda's hold at the benchmark's poses unstable at
//! 56 Hz with the estimate at 150 rad/s (the limit cycle seen in MuJoCo, joints 0 and 2 between
//! ±87 N·m) and less so at 200; on the five published arms in MuJoCo 200 rad/s completed 319
//! and 307 of 500 runs (two grids) where 150 rad/s completed 283 and 281 (BENCHMARKS.md).
//!
//! No allocation, bounded work (a dozen flops a joint).

use crate::MAX_DOF;

/// How the observer runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObserverOptions {
    /// Bandwidth `ω_o` of the load estimate, rad/s (the triple pole of the model-based
    /// observer); at most `0.25/dt`.
    pub bandwidth: f64,
    /// Bandwidth of the velocity estimate, rad/s (the triple pole of the kinematic observer the
    /// D term reads); at most `0.25/dt`.
    #[serde(default = "default_velocity_bandwidth")]
    pub velocity_bandwidth: f64,
    /// Gain of the tachometer's pull on the velocity estimate, 1/s (0: the encoder alone); at
    /// most `0.25/dt`.
    pub tachometer_gain: f64,
    /// Fraction of the load-torque estimate the servo adds to its command (0: estimate only,
    /// 1: all of it), dimensionless in [0, 1].
    pub compensation: f64,
}

fn default_velocity_bandwidth() -> f64 {
    ObserverOptions::default().velocity_bandwidth
}

impl Default for ObserverOptions {
    /// Load estimate at 20 rad/s, velocity at 200 rad/s, a tachometer gain of 15 s⁻¹, the load
    /// estimate not added to the command (see the [module doc](self) for why).
    fn default() -> Self {
        Self {
            bandwidth: 20.0,
            velocity_bandwidth: 200.0,
            tachometer_gain: 15.0,
            compensation: 0.0,
        }
    }
}

/// One joint's estimates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct JointEstimate {
    /// rad
    position: f64,
    /// rad/s
    velocity: f64,
    /// unexplained acceleration, rad/s²
    unexplained: f64,
}

/// The observer of every joint of an arm.
#[derive(Debug, Clone)]
pub struct Observer {
    dof: usize,
    dt: f64,
    options: ObserverOptions,
    joints: [JointEstimate; MAX_DOF],
    /// The kinematic observer's estimates (its third state the acceleration, rad/s²).
    kinematic: [JointEstimate; MAX_DOF],
    /// The acceleration the model predicts for the next period (rad/s²), from the last input.
    predicted: [f64; MAX_DOF],
    started: bool,
    /// Whether each joint's load estimate follows the readings (off: it keeps its value).
    adapting: [bool; MAX_DOF],
}

/// Why observer options were refused: the setting's name, its value and the reason.
pub(crate) fn check_options(
    o: &ObserverOptions,
    dt: f64,
) -> Result<(), (&'static str, f64, &'static str)> {
    let top = 0.25 / dt;
    if !(o.bandwidth > 0.0 && o.bandwidth <= top) {
        return Err((
            "observer.bandwidth",
            o.bandwidth,
            "must lie in (0, 0.25/dt] rad/s",
        ));
    }
    if !(o.velocity_bandwidth > 0.0 && o.velocity_bandwidth <= top) {
        return Err((
            "observer.velocity_bandwidth",
            o.velocity_bandwidth,
            "must lie in (0, 0.25/dt] rad/s",
        ));
    }
    if !(o.tachometer_gain >= 0.0 && o.tachometer_gain <= top) {
        return Err((
            "observer.tachometer_gain",
            o.tachometer_gain,
            "must lie in [0, 0.25/dt] 1/s",
        ));
    }
    if !(o.compensation >= 0.0 && o.compensation <= 1.0) {
        return Err((
            "observer.compensation",
            o.compensation,
            "must lie in [0, 1]",
        ));
    }
    Ok(())
}

impl Observer {
    /// An observer for `dof` joints at period `dt` (s); the options were checked by the caller.
    pub(crate) fn new(dof: usize, dt: f64, options: ObserverOptions) -> Self {
        Self {
            dof,
            dt,
            options,
            joints: [JointEstimate::default(); MAX_DOF],
            kinematic: [JointEstimate::default(); MAX_DOF],
            predicted: [0.0; MAX_DOF],
            started: false,
            adapting: [true; MAX_DOF],
        }
    }

    /// The options it runs with.
    pub fn options(&self) -> &ObserverOptions {
        &self.options
    }

    /// Start again from the reading `(position rad, velocity rad/s)`, no load estimated.
    pub(crate) fn reset(&mut self, position: &[f64], velocity: &[f64]) {
        for i in 0..self.dof {
            self.joints[i] = JointEstimate {
                position: position[i],
                velocity: velocity[i],
                unexplained: 0.0,
            };
            self.kinematic[i] = self.joints[i];
            self.predicted[i] = 0.0;
        }
        self.started = true;
    }

    /// Correct the estimates with a new reading taken `elapsed` s after the last (normally one
    /// period): the prediction from the last input over that time, then the encoder's and the
    /// tachometer's corrections. The first reading starts the observer.
    pub(crate) fn correct(&mut self, elapsed: f64, position: &[f64], velocity: &[f64]) {
        if !self.started {
            self.reset(position, velocity);
            return;
        }
        let w = self.options.bandwidth;
        let (l1, l2, l3) = (3.0 * w, 3.0 * w * w, w * w * w);
        let lv = self.options.tachometer_gain;
        let wv = self.options.velocity_bandwidth;
        let (k1, k2, k3) = (3.0 * wv, 3.0 * wv * wv, wv * wv * wv);
        // a long gap is integrated in steps of at most a period, so the correction stays stable
        let steps = ((elapsed / self.dt).round() as usize).clamp(1, 8);
        let h = elapsed / steps as f64;
        for i in 0..self.dof {
            let j = &mut self.joints[i];
            for _ in 0..steps {
                let e = position[i] - j.position;
                let a = self.predicted[i] + j.unexplained;
                j.position += h * (j.velocity + l1 * e);
                j.velocity += h * (a + l2 * e + lv * (velocity[i] - j.velocity));
                if self.adapting[i] {
                    j.unexplained += h * l3 * e;
                }
                let k = &mut self.kinematic[i];
                let e = position[i] - k.position;
                k.position += h * (k.velocity + k1 * e);
                k.velocity += h * (k.unexplained + k2 * e + lv * (velocity[i] - k.velocity));
                k.unexplained += h * k3 * e;
            }
        }
    }

    /// The input of the coming period: each joint's acceleration the nominal model predicts
    /// from the torques sent, `q̈_d + M⁻¹·(u − τ_ff)` (rad/s²).
    pub(crate) fn input(&mut self, predicted_acceleration: &[f64]) {
        self.predicted[..self.dof].copy_from_slice(&predicted_acceleration[..self.dof]);
    }

    /// Let the load estimate of `joint` follow the readings, or keep it where it is. A joint at
    /// rest against static friction absorbs any torque up to its breakaway: an estimate that
    /// followed it would wind up without bound and then, at the breakaway, throw the joint past
    /// its target (the stick-slip hunting of chapter 4). So the controller keeps it while a
    /// joint it holds is still.
    pub(crate) fn set_adapting(&mut self, joint: usize, adapting: bool) {
        self.adapting[joint] = adapting;
    }

    /// The velocity estimate of `joint`, rad/s: the kinematic observer's (the encoder and the
    /// tachometer, no model), so that an inertia the model has wrong does not bend it.
    pub fn velocity(&self, joint: usize) -> f64 {
        self.kinematic[joint].velocity
    }

    /// The acceleration estimate of `joint`, rad/s² (the kinematic observer's).
    pub fn acceleration(&self, joint: usize) -> f64 {
        self.kinematic[joint].unexplained
    }

    /// The position estimate of `joint`, rad.
    pub fn position(&self, joint: usize) -> f64 {
        self.joints[joint].position
    }

    /// The acceleration of `joint` the nominal model does not explain, rad/s² (the load
    /// torques are `−M·w`).
    pub fn unexplained(&self, joint: usize) -> f64 {
        self.joints[joint].unexplained
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit inertia under a constant unknown load: the observer's load estimate converges to
    /// the load, and its velocity to the true velocity, with the settling a triple pole at
    /// 60 rad/s gives (catches a sign error in the load, a gain that does not converge, the
    /// tachometer pulling the wrong way).
    #[test]
    fn finds_a_constant_load_and_the_velocity() {
        let dt = 1e-3;
        let sixty = ObserverOptions {
            bandwidth: 60.0,
            ..ObserverOptions::default()
        };
        let mut o = Observer::new(1, dt, sixty);
        let (j, load) = (0.5, 2.0);
        let (mut p, mut v) = (0.0, 0.0);
        let u = 1.0; // the drive pushes 1 N·m, the model asks for nothing; the load resists 2
        o.correct(dt, &[p], &[v]);
        for _ in 0..400 {
            o.input(&[u / j]);
            // exact integration of the true joint over one period
            let a = (u - load) / j;
            p += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
            o.correct(dt, &[p], &[v]);
        }
        // within 1 %: the forward-Euler correction leaves a bias of order ω·dt of a per cent
        assert!(
            (-j * o.unexplained(0) - load).abs() < 1e-2 * load,
            "{}",
            -j * o.unexplained(0)
        );
        // the kinematic estimate follows the ramp a tick or two late (under 1 %)
        assert!(
            (o.velocity(0) - v).abs() < 1e-2 * v.abs(),
            "{} vs {v}",
            o.velocity(0)
        );
        // after 50 ms it is not yet settled: the pole is where it was put, not faster
        let mut o = Observer::new(1, dt, sixty);
        let (mut p, mut v) = (0.0, 0.0);
        o.correct(dt, &[p], &[v]);
        for _ in 0..50 {
            o.input(&[u / j]);
            let a = (u - load) / j;
            p += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
            o.correct(dt, &[p], &[v]);
        }
        // a triple pole at 60 rad/s after 50 ms: 1 − e^{−3}(1 + 3 + 4.5) = 0.577 of the step
        let frac = -j * o.unexplained(0) / load;
        assert!(frac > 0.45 && frac < 0.7, "{frac}");
    }

    /// The tachometer's noise reaches the velocity estimate attenuated: with 20 % noise on a
    /// steady 1 rad/s, the estimate's spread is under a tenth of the tachometer's (catches a
    /// tachometer gain applied as a weight of one, or the estimate taken from the tachometer).
    #[test]
    fn the_tachometer_noise_is_attenuated() {
        let dt = 1e-3;
        let mut o = Observer::new(1, dt, ObserverOptions::default());
        let v = 1.0;
        let mut p = 0.0;
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut noise = || {
            // a sum of 12 uniforms, minus 6: unit variance
            let mut s = 0.0;
            for _ in 0..12 {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                s += (state >> 11) as f64 / (1u64 << 53) as f64;
            }
            s - 6.0
        };
        o.correct(dt, &[p], &[v]);
        let mut sum2 = 0.0;
        let mut k = 0;
        for tick in 0..3000 {
            o.input(&[0.0]);
            p += v * dt;
            let quantised = (p / 1e-5).round() * 1e-5;
            o.correct(dt, &[quantised], &[v + 0.2 * v * noise()]);
            if tick > 500 {
                sum2 += (o.velocity(0) - v).powi(2);
                k += 1;
            }
        }
        let sd = (sum2 / k as f64).sqrt();
        assert!(sd < 0.02, "{sd}");
    }

    /// Options out of range are named.
    #[test]
    fn options_are_checked() {
        let dt = 1e-3;
        assert!(check_options(&ObserverOptions::default(), dt).is_ok());
        for (o, name) in [
            (
                ObserverOptions {
                    bandwidth: 0.0,
                    ..Default::default()
                },
                "observer.bandwidth",
            ),
            (
                ObserverOptions {
                    bandwidth: 300.0,
                    ..Default::default()
                },
                "observer.bandwidth",
            ),
            (
                ObserverOptions {
                    bandwidth: f64::NAN,
                    ..Default::default()
                },
                "observer.bandwidth",
            ),
            (
                ObserverOptions {
                    tachometer_gain: -1.0,
                    ..Default::default()
                },
                "observer.tachometer_gain",
            ),
            (
                ObserverOptions {
                    compensation: 1.5,
                    ..Default::default()
                },
                "observer.compensation",
            ),
        ] {
            assert_eq!(check_options(&o, dt).unwrap_err().0, name);
        }
    }
}
