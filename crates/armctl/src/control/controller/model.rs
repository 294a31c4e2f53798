//! The nominal model's part of a tick: the feed-forward (the whole model at the planned state,
//! or the paper-era partial terms), the identified payload's torque, and the payload
//! identification fed by the observer's load estimate.

use super::mode::Mode;
use super::Controller;
use crate::arm::dynamics::{gravity, inverse_dynamics_from, mass_matrix};
use crate::control::events::EventKind;
use crate::control::payload::{regressor, PayloadEstimate, PAYLOAD_PARAMETERS};
use crate::plan::JointState;
use crate::MAX_DOF;

impl Controller {
    /// One tick of the payload identification: while a move is followed, the regressor at the
    /// observer's state, lagged as the load estimate is, against the load estimate; an event
    /// when the move's first estimate is ready.
    pub(super) fn identify_payload(&mut self, t: f64) {
        let n = self.n;
        let (Some(id), Some(o)) = (&mut self.payload_id, &self.observer) else {
            return;
        };
        let Mode::Moving { active: cur } = self.mode else {
            return;
        };
        if cur.stop {
            return;
        }
        let q: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { o.position(i) } else { 0.0 });
        let v: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { o.velocity(i) } else { 0.0 });
        let a: [f64; MAX_DOF] =
            core::array::from_fn(|i| if i < n { o.acceleration(i) } else { 0.0 });
        let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
        if regressor(&self.model, &q[..n], &v[..n], &a[..n], &mut y).is_err() {
            return;
        }
        let k = (o.options().bandwidth * self.dt).min(1.0);
        let rows = &mut *self.payload_rows;
        for i in 0..n {
            for p in 0..PAYLOAD_PARAMETERS {
                rows[0][i][p] += k * (y[i][p] - rows[0][i][p]);
                rows[1][i][p] += k * (rows[0][i][p] - rows[1][i][p]);
                rows[2][i][p] += k * (rows[1][i][p] - rows[2][i][p]);
            }
        }
        if id.update(&rows[2][..n], &self.load[..n]).is_err() || self.payload_reported {
            return;
        }
        if let Some(e) = id.estimate() {
            self.payload_reported = true;
            self.emit(
                t,
                EventKind::PayloadEstimate {
                    move_id: cur.id,
                    mass: e.mass,
                    com: e.com,
                    mass_std: e.mass_std,
                },
            );
        }
    }

    /// The payload identification's estimate: mass (kg), centre of mass (m, flange frame) and
    /// their standard deviations; `None` without identification, or before the data tell the
    /// mass (it needs motion: nothing is identified before the first move).
    pub fn payload_estimate(&self) -> Option<PayloadEstimate> {
        self.payload_id.as_ref().and_then(|id| id.estimate())
    }

    /// The identified payload's torque at the planned state (N·m) added into `total` where the
    /// servo's options feed it forward and the estimate is ready: `Y(q_d, q̇_d, q̈_d)·φ̂`. Kept
    /// apart from the nominal feed-forward, which the observer takes to produce the planned
    /// acceleration: the payload stays unexplained to the observer, so the identification keeps
    /// seeing the whole payload rather than what the feed-forward has not yet carried (fed
    /// back, it settled at half the mass).
    pub(super) fn payload_feedforward(
        &self,
        reference: &[JointState; MAX_DOF],
        total: &mut [f64; MAX_DOF],
    ) {
        let n = self.n;
        let (true, Some(id)) = (self.servo.options().feedforward.payload, &self.payload_id) else {
            return;
        };
        if !id.ready() {
            return;
        }
        let q: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].position);
        let v: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].velocity);
        let phi = id.payload_parameters();
        let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
        if regressor(
            &self.model,
            &q[..n],
            &v[..n],
            &self.smoothed_acceleration[..n],
            &mut y,
        )
        .is_err()
        {
            return;
        }
        for i in 0..n {
            let tau: f64 = (0..PAYLOAD_PARAMETERS).map(|p| y[i][p] * phi[p]).sum();
            if tau.is_finite() {
                total[i] += tau;
            }
        }
    }

    /// The nominal model's torque for the reference (N·m) into `ff`: the whole model at the
    /// planned state, or the paper-era partial terms (gravity at the measured pose, the
    /// planned acceleration through the inertia), as the servo's options say. A pose the
    /// dynamics refuse gives no feed-forward.
    pub(super) fn nominal_feedforward(
        &self,
        reference: &[JointState; MAX_DOF],
        ff: &mut [f64; MAX_DOF],
    ) {
        let n = self.n;
        let fo = self.servo.options().feedforward;
        if fo.model {
            let q: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].position);
            let v: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].velocity);
            let a = self.smoothed_acceleration;
            if inverse_dynamics_from(
                &self.model,
                &self.settings.chain,
                &q[..n],
                &v[..n],
                &a[..n],
                &mut ff[..n],
                None,
            )
            .is_err()
            {
                *ff = [0.0; MAX_DOF];
                return;
            }
            for (i, j) in self.model.joints().iter().enumerate() {
                let d = &j.drive;
                let coulomb = if v[i] >= 0.0 {
                    d.coulomb_link(true)
                } else {
                    d.coulomb_link(false)
                };
                ff[i] +=
                    d.armature() * a[i] + d.viscous_link() * v[i] + coulomb * (v[i] / 0.01).tanh();
            }
            return;
        }
        if fo.gravity && gravity(&self.model, &self.position[..n], &mut ff[..n]).is_err() {
            *ff = [0.0; MAX_DOF];
        }
        if fo.acceleration {
            let mut m = [0.0; MAX_DOF * MAX_DOF];
            if mass_matrix(&self.model, &self.position[..n], &mut m[..n * n]).is_ok() {
                for r in 0..n {
                    let mut s = self.model.joints()[r].drive.armature() * reference[r].acceleration;
                    for c in 0..n {
                        s += m[r * n + c] * reference[c].acceleration;
                    }
                    ff[r] += s;
                }
            }
        }
    }
}
