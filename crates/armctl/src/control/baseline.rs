//! The controllers the paper's scheme is measured against.
//!
//! * [`StepPid`] — the servo alone, its reference stepped to the target at once: PID "to a
//!   commanded position", no plan (chapter 4's starting point).
//! * [`ComputedTorque`] — the textbook model-based controller given what no real controller
//!   has: the exact model, payload and the water's drag included. `τ = M(q)·(q̈_d + K_p·e + K_d·ė + K_i·∫e) +
//!   J_a·(…) + C(q, q̇_d)·q̇_d + g(q) + friction(q̇_d)`, on a plan slowed down uniformly by a
//!   factor `k` (the oracle's feasible time scale). It is the oracle of the benchmark: not
//!   realisable without a-priori knowledge. Its velocity feedback is the encoder's difference
//!   over one tick (through the model's inertia, the tachometer's noise would dominate).
//!
//! The other baselines are configurations of [`Controller`](super::Controller): the servo on a
//! fixed plan (supervisor off), and the industrial abort-and-hold
//! ([`AlarmAction::AbortAndHold`](super::AlarmAction)).

use super::events::ControlState;
use super::servo::{JointGains, Servo, ServoOptions};
use super::{ControlError, JointController};
use crate::arm::dynamics::inverse_dynamics;
use crate::arm::ArmModel;
use crate::plan::{AnyDofTrajectory, JointState};
use crate::signals::{Measurement, Torques};
use crate::MAX_DOF;

fn check(n: usize, t: f64, m: &Measurement) -> Result<(), ControlError> {
    if m.dof() != n {
        return Err(ControlError::Length {
            what: "measurement",
            expected: n,
            got: m.dof(),
        });
    }
    if !t.is_finite() {
        return Err(ControlError::NonFiniteTime { value: t });
    }
    for i in 0..n {
        for (quantity, value) in [("position", m.position[i]), ("velocity", m.velocity[i])] {
            if !value.is_finite() {
                return Err(ControlError::NotFinite {
                    joint: i,
                    quantity,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// PID to a step target: the servo with its reference at the target, at rest, from the start.
#[derive(Debug, Clone)]
pub struct StepPid {
    servo: Servo,
    reference: [JointState; MAX_DOF],
    n: usize,
    e1: [f64; MAX_DOF],
}

impl StepPid {
    /// The servo with `gains` and torque limits `max_torque` (N·m, derated with speed towards
    /// each drive's `no_load_speed`, rad/s) at period `dt` (s), holding `target` (rad) from the
    /// first tick. Slices must have one entry per joint.
    pub fn new(
        dt: f64,
        gains: &[JointGains],
        max_torque: &[f64],
        no_load_speed: &[f64],
        options: ServoOptions,
        target: &[f64],
    ) -> Result<Self, ControlError> {
        let n = target.len();
        if n == 0
            || n > MAX_DOF
            || gains.len() != n
            || max_torque.len() != n
            || no_load_speed.len() != n
        {
            return Err(ControlError::Length {
                what: "gains, torque limits and target",
                expected: n,
                got: gains.len().min(max_torque.len()),
            });
        }
        let mut servo = Servo::new(dt, gains, max_torque, no_load_speed, options);
        servo.set_holding(true);
        let mut reference = [JointState::default(); MAX_DOF];
        for i in 0..n {
            reference[i].position = target[i];
        }
        Ok(Self {
            servo,
            reference,
            n,
            e1: [0.0; MAX_DOF],
        })
    }
}

impl JointController for StepPid {
    fn update(&mut self, t: f64, m: &Measurement) -> Result<Torques, ControlError> {
        check(self.n, t, m)?;
        let mut out = Torques::zeros(self.n).map_err(|_| ControlError::Length {
            what: "arm",
            expected: MAX_DOF,
            got: self.n,
        })?;
        let ff = [0.0; MAX_DOF];
        self.servo.command(
            &self.reference[..self.n],
            &m.position,
            &m.velocity,
            &ff[..self.n],
            &mut out,
        );
        for i in 0..self.n {
            self.e1[i] = self.servo.integrated_error(i);
        }
        Ok(out)
    }
    fn reference(&self) -> &[JointState] {
        &self.reference[..self.n]
    }
    fn state(&self) -> ControlState {
        ControlState::Holding
    }
    fn integrated_error(&self) -> [f64; MAX_DOF] {
        self.e1
    }
    fn saturation(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| {
            if i < self.n {
                self.servo.saturation(i)
            } else {
                0.0
            }
        })
    }
}

/// Efforts the environment applies to the joints (N·m) at positions `q` (rad) and velocities
/// `qd` (rad/s), written into the last argument: what an exact model adds beyond the arm's own
/// dynamics (the water's drag, say).
pub type Environment = std::sync::Arc<dyn Fn(&[f64], &[f64], &mut [f64]) + Send + Sync>;

/// Computed torque with the exact model (see the module doc).
#[derive(Clone)]
pub struct ComputedTorque {
    model: ArmModel,
    environment: Option<Environment>,
    friction: bool,
    plans: Vec<AnyDofTrajectory>,
    scale: f64,
    start: Option<f64>,
    dt: f64,
    /// Closed-loop bandwidth of the error dynamics, rad/s.
    omega: f64,
    max_torque: [f64; MAX_DOF],
    integral: [f64; MAX_DOF],
    reference: [JointState; MAX_DOF],
    e1: [f64; MAX_DOF],
    n: usize,
    done: bool,
    last_position: [f64; MAX_DOF],
    clamped: [f64; MAX_DOF],
}

impl core::fmt::Debug for ComputedTorque {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ComputedTorque")
            .field("model", &self.model.name)
            .field("scale", &self.scale)
            .field("omega", &self.omega)
            .finish_non_exhaustive()
    }
}

impl ComputedTorque {
    /// The same controller, compensating `environment`'s efforts as well (the exact model of
    /// what the arm moves in).
    pub fn with_environment(mut self, environment: Environment) -> Self {
        self.environment = Some(environment);
        self
    }

    /// Follow `plans` one after the other (a chain), slowed down by `scale ≥ 1`, with the exact
    /// `model` (the true arm, payload included; `friction` adds its drives' viscous and Coulomb
    /// friction), error dynamics with a triple pole at `−omega` (rad/s), commands clamped to
    /// `max_torque` (N·m), period `dt` (s).
    pub fn new(
        model: ArmModel,
        friction: bool,
        plans: Vec<AnyDofTrajectory>,
        scale: f64,
        omega: f64,
        max_torque: &[f64],
        dt: f64,
    ) -> Result<Self, ControlError> {
        let n = model.dof();
        if plans.is_empty() || plans.iter().any(|p| p.dof() != n) || max_torque.len() != n {
            return Err(ControlError::Length {
                what: "plans and torque limits",
                expected: n,
                got: max_torque.len(),
            });
        }
        if !(scale >= 1.0 && scale.is_finite()) {
            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                joint: None,
                quantity: "scale",
                value: scale,
                reason: "must be finite and at least 1",
            }));
        }
        let mut t = [0.0; MAX_DOF];
        t[..n].copy_from_slice(max_torque);
        Ok(Self {
            model,
            environment: None,
            friction,
            plans,
            scale,
            start: None,
            dt,
            omega,
            max_torque: t,
            integral: [0.0; MAX_DOF],
            reference: [JointState::default(); MAX_DOF],
            e1: [0.0; MAX_DOF],
            n,
            done: false,
            last_position: [f64::NAN; MAX_DOF],
            clamped: [0.0; MAX_DOF],
        })
    }
}

impl JointController for ComputedTorque {
    fn update(&mut self, t: f64, m: &Measurement) -> Result<Torques, ControlError> {
        check(self.n, t, m)?;
        let n = self.n;
        let t0 = *self.start.get_or_insert(t);
        let k = self.scale;
        // the plan of the chain that covers this instant
        let mut tau_p = (t - t0) / k;
        let mut idx = 0;
        while idx + 1 < self.plans.len() && tau_p >= self.plans[idx].duration() {
            tau_p -= self.plans[idx].duration();
            idx += 1;
        }
        self.done = idx + 1 == self.plans.len() && tau_p >= self.plans[idx].duration();
        let mut st = [JointState::default(); MAX_DOF];
        self.plans[idx].at_into(tau_p, &mut st[..n]);
        let w = self.omega;
        let mut a_cmd = [0.0; MAX_DOF];
        let mut qd_d = [0.0; MAX_DOF];
        for i in 0..n {
            let r = JointState {
                position: st[i].position,
                velocity: st[i].velocity / k,
                acceleration: st[i].acceleration / (k * k),
            };
            self.reference[i] = r;
            let e = r.position - m.position[i];
            // the encoder's difference over a tick: the tachometer's noise through the model's
            // inertia would make the oracle a noise source
            let v = if self.last_position[i].is_finite() {
                (m.position[i] - self.last_position[i]) / self.dt
            } else {
                m.velocity[i]
            };
            self.last_position[i] = m.position[i];
            let ed = r.velocity - v;
            // integrate only inside the drive's range, and not within half a milliradian once
            // the plan has ended: with stiction, an integrator nudging a joint that rests just
            // off its target winds up until it breaks away, over and over
            if self.clamped[i] * e <= 0.0 && !(self.done && e.abs() < 5e-4) {
                self.integral[i] += e * self.dt;
            }
            self.e1[i] = e;
            a_cmd[i] =
                r.acceleration + 3.0 * w * w * e + 3.0 * w * ed + w * w * w * self.integral[i];
            qd_d[i] = r.velocity;
        }
        // C(q, q̇_d)·q̇_d + g(q) + M(q)·a_cmd in one inverse-dynamics call
        let mut tau = [0.0; MAX_DOF];
        inverse_dynamics(
            &self.model,
            &m.position,
            &qd_d[..n],
            &a_cmd[..n],
            &mut tau[..n],
        )?;
        if let Some(env) = &self.environment {
            let mut ext = [0.0; MAX_DOF];
            env(&m.position, &qd_d[..n], &mut ext[..n]);
            for i in 0..n {
                tau[i] -= ext[i];
            }
        }
        let mut out = Torques::zeros(n).map_err(|_| ControlError::Length {
            what: "arm",
            expected: MAX_DOF,
            got: n,
        })?;
        for (i, j) in self.model.joints().iter().enumerate() {
            let d = &j.drive;
            let mut u = tau[i] + d.armature() * a_cmd[i];
            if self.friction {
                let v = qd_d[i];
                u += d.viscous_link() * v
                    + if v > 0.0 {
                        d.coulomb_link(true)
                    } else if v < 0.0 {
                        -d.coulomb_link(false)
                    } else {
                        0.0
                    };
            }
            out[i] = u.clamp(-self.max_torque[i], self.max_torque[i]);
            self.clamped[i] = if u > self.max_torque[i] {
                1.0
            } else if u < -self.max_torque[i] {
                -1.0
            } else {
                0.0
            };
        }
        Ok(out)
    }
    fn reference(&self) -> &[JointState] {
        &self.reference[..self.n]
    }
    fn state(&self) -> ControlState {
        match (self.start, self.done) {
            (None, _) => ControlState::Idle,
            (Some(_), false) => ControlState::Moving,
            (Some(_), true) => ControlState::Holding,
        }
    }
    fn integrated_error(&self) -> [f64; MAX_DOF] {
        self.e1
    }
    fn saturation(&self) -> [f64; MAX_DOF] {
        self.clamped
    }
}
