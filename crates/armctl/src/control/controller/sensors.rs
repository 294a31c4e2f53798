//! The readings' checks: finite, plausible, fresh, and consistent with the last one (an encoder
//! jump the tachometer does not explain; over a window, a tachometer that disagrees with the
//! encoder).

use super::Controller;
use crate::control::events::FaultReason;
use crate::signals::Measurement;
use crate::MAX_DOF;

/// Largest change of a joint's encoder between consecutive readings beyond what its
/// tachometer says it moved (half that displacement is allowed on top), rad (m): a larger one
/// is a glitch ([`FaultReason::PositionJump`]).
pub const JUMP_TOLERANCE: f64 = 5e-3;
/// Readings over which the tachometer's integral is compared with the encoder's displacement
/// ([`FaultReason::TachometerDisagrees`]).
pub const TACHOMETER_WINDOW: usize = 50;
/// Disagreement allowed between the tachometer's integral and the encoder's displacement over
/// the window beyond 30 % of the larger, rad (m). Besides it, the window allows half a period
/// of timing between the two readings: a drive that reports its speed as the mean over the
/// last period (its encoder differentiated), and a simulator that integrates position with the
/// velocity at the end of the step (MuJoCo's semi-implicit Euler), give displacements that
/// differ from the trapezoid of the readings by `dt·(v_k − v_{k−1})/2` a reading; over the
/// window that sums to half a period times the change of speed: 5 mrad on the SO-101's shoulder
/// reversing from +7 to −3 rad/s within the window, against a net displacement near zero.
pub const TACHOMETER_TOLERANCE: f64 = 2e-3;

/// A full window's span (s) and its sums per joint: encoder, tachometer, timing allowance (rad).
pub(super) type WindowSums<'a> = (
    f64,
    &'a [f64; MAX_DOF],
    &'a [f64; MAX_DOF],
    &'a [f64; MAX_DOF],
);

/// The tachometer against the encoder: each joint's per-reading displacements over the last
/// [`TACHOMETER_WINDOW`] consecutive readings, both ways, and half a period times each
/// reading's change of speed (the timing allowance), in rings.
#[derive(Debug, Clone)]
pub(super) struct SensorCheck {
    encoder: [[f64; TACHOMETER_WINDOW]; MAX_DOF],
    tachometer: [[f64; TACHOMETER_WINDOW]; MAX_DOF],
    skew: [[f64; TACHOMETER_WINDOW]; MAX_DOF],
    sum_encoder: [f64; MAX_DOF],
    sum_tachometer: [f64; MAX_DOF],
    sum_skew: [f64; MAX_DOF],
    span: [f64; TACHOMETER_WINDOW],
    sum_span: f64,
    head: usize,
    filled: usize,
}

impl SensorCheck {
    pub(super) fn new() -> Self {
        Self {
            encoder: [[0.0; TACHOMETER_WINDOW]; MAX_DOF],
            tachometer: [[0.0; TACHOMETER_WINDOW]; MAX_DOF],
            skew: [[0.0; TACHOMETER_WINDOW]; MAX_DOF],
            sum_encoder: [0.0; MAX_DOF],
            sum_tachometer: [0.0; MAX_DOF],
            sum_skew: [0.0; MAX_DOF],
            span: [0.0; TACHOMETER_WINDOW],
            sum_span: 0.0,
            head: 0,
            filled: 0,
        }
    }
    pub(super) fn clear(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.sum_encoder = [0.0; MAX_DOF];
        self.sum_tachometer = [0.0; MAX_DOF];
        self.sum_skew = [0.0; MAX_DOF];
        self.sum_span = 0.0;
    }
    /// One reading's displacements and timing allowance (rad) over `dt` (s); the window's span
    /// (s) and sums once it is full.
    pub(super) fn push(
        &mut self,
        n: usize,
        dt: f64,
        encoder: &[f64],
        tachometer: &[f64],
        skew: &[f64],
    ) -> Option<WindowSums<'_>> {
        let h = self.head;
        let full = self.filled == TACHOMETER_WINDOW;
        for i in 0..n {
            if full {
                self.sum_encoder[i] -= self.encoder[i][h];
                self.sum_tachometer[i] -= self.tachometer[i][h];
                self.sum_skew[i] -= self.skew[i][h];
            }
            self.encoder[i][h] = encoder[i];
            self.tachometer[i][h] = tachometer[i];
            self.skew[i][h] = skew[i];
            self.sum_encoder[i] += encoder[i];
            self.sum_tachometer[i] += tachometer[i];
            self.sum_skew[i] += skew[i];
        }
        if full {
            self.sum_span -= self.span[h];
        } else {
            self.filled += 1;
        }
        self.span[h] = dt;
        self.sum_span += dt;
        self.head = (h + 1) % TACHOMETER_WINDOW;
        if self.head == 0 {
            // recompute once per wrap so rounding cannot accumulate
            for i in 0..n {
                self.sum_encoder[i] = self.encoder[i].iter().sum();
                self.sum_tachometer[i] = self.tachometer[i].iter().sum();
                self.sum_skew[i] = self.skew[i].iter().sum();
            }
            self.sum_span = self.span.iter().sum();
        }
        (self.filled == TACHOMETER_WINDOW).then_some((
            self.sum_span,
            &self.sum_encoder,
            &self.sum_tachometer,
            &self.sum_skew,
        ))
    }
}

impl Controller {
    /// Whether a reading can be used; the fault it causes if not.
    pub(super) fn check_measurement(&self, t: f64, m: &Measurement) -> Option<FaultReason> {
        for i in 0..self.n {
            for (quantity, value) in [("position", m.position[i]), ("velocity", m.velocity[i])] {
                if !value.is_finite() {
                    return Some(FaultReason::NonFiniteMeasurement {
                        joint: i,
                        quantity,
                        value,
                    });
                }
            }
            let p = m.position[i];
            if p < self.settings.plausible_lo[i] || p > self.settings.plausible_hi[i] {
                let bound = if p < self.settings.plausible_lo[i] {
                    self.settings.plausible_lo[i]
                } else {
                    self.settings.plausible_hi[i]
                };
                return Some(FaultReason::ImplausibleMeasurement {
                    joint: i,
                    quantity: "position",
                    value: p,
                    bound,
                });
            }
            let v = m.velocity[i];
            if v.abs() > self.settings.plausible_speed[i] {
                return Some(FaultReason::ImplausibleMeasurement {
                    joint: i,
                    quantity: "velocity",
                    value: v,
                    bound: self.settings.plausible_speed[i],
                });
            }
        }
        if !m.time.is_finite() || m.time < self.m_time_last {
            return Some(FaultReason::TimeNotAdvancing {
                time: m.time,
                last: self.m_time_last,
            });
        }
        let age = t - m.time;
        if age > self.settings.stale_after {
            return Some(FaultReason::StaleMeasurement {
                age,
                limit: self.settings.stale_after,
            });
        }
        None
    }

    /// The reading against the last one used: an encoder jump the tachometer does not explain,
    /// and (over the window) a tachometer that disagrees with the encoder. Consecutive readings
    /// only (at most two periods apart, the last one used): across a gap the arm may have moved
    /// as nothing recorded, and the window starts again.
    pub(super) fn check_consistency(&mut self, m: &Measurement) -> Option<FaultReason> {
        let n = self.n;
        let dt_m = m.time - self.m_time_last;
        let consecutive = self.last_good && dt_m > 0.0 && dt_m <= 2.0 * self.dt;
        if !consecutive {
            self.sensor_check.clear();
            return None;
        }
        let mut encoder = [0.0; MAX_DOF];
        let mut tachometer = [0.0; MAX_DOF];
        let mut skew = [0.0; MAX_DOF];
        for i in 0..n {
            let jump = m.position[i] - self.position[i];
            let expected = 0.5 * (m.velocity[i] + self.velocity[i]) * dt_m;
            if (jump - expected).abs() > JUMP_TOLERANCE + 0.5 * expected.abs() {
                return Some(FaultReason::PositionJump {
                    joint: i,
                    jump,
                    expected,
                });
            }
            encoder[i] = jump;
            tachometer[i] = expected;
            skew[i] = 0.5 * (m.velocity[i] - self.velocity[i]) * dt_m;
        }
        let (window, enc, tach, skew) =
            self.sensor_check
                .push(n, dt_m, &encoder[..n], &tachometer[..n], &skew[..n])?;
        (0..n)
            .find(|&i| {
                (enc[i] - tach[i]).abs()
                    > 0.3 * enc[i].abs().max(tach[i].abs()) + TACHOMETER_TOLERANCE + skew[i].abs()
            })
            .map(|joint| FaultReason::TachometerDisagrees {
                joint,
                window,
                tachometer: tach[joint],
                encoder: enc[joint],
            })
    }
}
