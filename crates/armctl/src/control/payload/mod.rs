//! Online identification of a payload held at the flange: its mass, centre of mass and, if
//! asked, its rotational inertia, from the joint torques the nominal model does not explain
//! (the [observer](super::observer)'s load-torque estimate, or a torque sensor's reading less
//! the model's torque).
//!
//! # The model
//!
//! A rigid body fixed to the flange adds to the joint efforts the arm needs
//!
//! ```text
//! τ_p(q, q̇, q̈) = Y(q, q̇, q̈)·φ          (N·m for a revolute joint, N for a prismatic one)
//! φ = (m, m·cx, m·cy, m·cz, Ixx, Iyy, Izz, Ixy, Iyz, Ixz)
//! ```
//!
//! linear in its ten inertial parameters, all in the flange frame: the mass `m` (kg), the first
//! moment `m·c` (kg·m, `c` the centre of mass) and the second moments about the flange origin
//! `I_O = I_c + m·(|c|²·1 − c·cᵀ)` (kg·m², `I_c` the inertia about the centre of mass), in the
//! order [`Inertia::from_components`](crate::arm::Inertia::from_components) takes them.
//! [`regressor`] builds `Y` without allocating: a forward recursion of the links' spatial
//! velocities and accelerations in the base frame (gravity entering as an upward acceleration
//! of the base, Coriolis and centripetal terms from the axes' motion) gives the flange's angular
//! velocity `ω`, angular acceleration `α` and the acceleration `a` of its origin; Newton–Euler
//! on the payload in the flange frame gives the wrench the flange must apply,
//!
//! ```text
//! f = m·a + α × h + ω × (ω × h)                  (N)
//! n = I_O·α + ω × (I_O·ω) + h × a                (N·m, about the flange origin)
//! ```
//!
//! (`h = m·c`), and the flange's geometric Jacobian carries it to the joints, `τ_p = Jᵀ·(f, n)`.
//! `Y` depends on the arm's kinematics and gravity only: a payload the model already carries
//! ([`ArmModel::payload`]) changes nothing in it, and `Y·φ` is what one more payload `φ` adds.
//!
//! Holding still (`q̇ = q̈ = 0`), `a = −g` and `Y` reduces to gravity: the joints then see the
//! weight `m·g` and its moment `h × g`, which give the mass and the components of the centre
//! of mass perpendicular to gravity (in the flange frame); the component along gravity and the
//! rotational inertia need motion, or holding at poses that turn the flange ([`static_regressor`]).
//!
//! # The estimator
//!
//! [`PayloadEstimator`] runs recursive least squares with exponential forgetting: each
//! [`update`](PayloadEstimator::update) first divides the covariance `P` by the forgetting
//! factor `λ` (data `k` updates old weigh `λᵏ`: at 1 kHz, `λ = 0.98` remembers about 50 ms),
//! then takes each joint's row `y` and measured load torque `z` as one scalar measurement of
//! standard deviation `σ` ([`PayloadEstimatorOptions::torque_noise`]):
//!
//! ```text
//! s = σ² + yᵀ·P·y      φ̂ ← φ̂ + P·y·(z − yᵀ·φ̂)/s      P ← P − (P·y)(P·y)ᵀ/s
//! ```
//!
//! which is the vector update of all joints at once, done row by row. A direction the data do
//! not excite (the centre of mass along gravity while holding still; the rotational inertia on
//! slow moves) would have its variance grow by `1/λ` each update without bound; instead no
//! parameter's variance is let grow past its prior ([`PayloadEstimatorOptions::prior_mass_std`]
//! and the others): where forgetting would take it there, its row and column of `P` are scaled
//! back (`P ← D·P·D`, `D` diagonal, which keeps `P` positive definite).
//!
//! The rotational inertia is poorly excited on most moves and its torques are small; by
//! default only the first four parameters are identified ([`ParameterSet::MassAndCentre`]),
//! the payload taken as a point mass at its centre: the second moments about the flange origin
//! such a point has, `m·(|c|²·1 − c·cᵀ)`, are predicted from the current estimate and taken out
//! of the torques (neglecting them instead biases the estimate: for 2 kg 5 cm off the flange of
//! the PUMA 560 moving every joint at 0.5–1.5 Hz, by about 1 % of the mass and 2 mm of the
//! centre, and by several per cent on faster wrist motion). Only the inertia about the centre
//! of mass is then neglected, and shows as unmodelled torque.
//!
//! No allocation, bounded work: an update is at most [`MAX_DOF`] rank-one updates of a
//! 10 × 10 matrix.

use crate::arm::{link_poses_and_axes, ArmModel, JointAxis, JointKind, Payload};
use crate::MAX_DOF;
use nalgebra::{Isometry3, Matrix3, Vector3};

/// Number of inertial parameters of a rigid payload: mass (kg), first moment of mass (3, kg·m)
/// and second moments about the flange origin (6, kg·m²).
pub const PAYLOAD_PARAMETERS: usize = 10;

/// The joint-torque regressor of the payload parameters: row `j` is joint `j`'s effort (N·m
/// or N) per unit of each parameter (per kg, per kg·m, per kg·m²); rows past the arm's joints
/// are zero.
pub type Regressor = [[f64; PAYLOAD_PARAMETERS]; MAX_DOF];

/// Below this mass estimate (kg) the centre of mass is not reported: `m·c / m` has no meaning
/// when there is no mass to place.
pub const MIN_MASS_FOR_COM: f64 = 1e-3;

/// With [`ParameterSet::MassAndCentre`] the payload is taken as a point mass at its centre of
/// mass; while an estimate puts that centre farther than this from the flange (m), the second
/// moments predicted from it are those of a point this far out along the same direction.
pub const POINT_MASS_REACH: f64 = 1.0;

/// The estimate is reported once the mass's standard deviation has fallen below this fraction
/// of its prior (and enough updates were taken): the data then say something of the mass.
pub const READY_FRACTION: f64 = 0.5;

/// Why payload identification refused a call or a setting. Nothing is changed by a refused
/// call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PayloadError {
    /// A slice has the wrong number of entries.
    #[error("{what} has {got} entries, expected {expected}")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Entries it must have (at most, for the joints of an update: [`MAX_DOF`]).
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// An input is NaN or infinite.
    #[error("joint {joint}: {quantity} is {value}, not a finite number")]
    NotFinite {
        /// Index of the joint (0-based) the value belongs to.
        joint: usize,
        /// Which input.
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// A setting of [`PayloadEstimatorOptions`] is out of range.
    #[error("{quantity} = {value} is invalid: {reason}")]
    InvalidOption {
        /// Which setting (the field's name).
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
}

#[inline]
fn check_input(what: &'static str, s: &[f64], n: usize) -> Result<(), PayloadError> {
    if s.len() != n {
        return Err(PayloadError::Length {
            what,
            expected: n,
            got: s.len(),
        });
    }
    match s.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(PayloadError::NotFinite {
            quantity: what,
            joint: index,
            value: s[index],
        }),
        None => Ok(()),
    }
}

/// The ten parameters `φ` of `payload` (mass kg, centre of mass m and inertia about it kg·m²,
/// in the flange frame): `(m, m·cx, m·cy, m·cz, Ixx, Iyy, Izz, Ixy, Iyz, Ixz)`, the second
/// moments about the flange origin (kg·m²).
pub fn payload_parameters(payload: &Payload) -> [f64; PAYLOAD_PARAMETERS] {
    let m = payload.mass;
    let c = payload.com;
    let io = payload.inertia + (Matrix3::from_diagonal_element(c.dot(&c)) - c * c.transpose()) * m;
    [
        m,
        m * c.x,
        m * c.y,
        m * c.z,
        io[(0, 0)],
        io[(1, 1)],
        io[(2, 2)],
        io[(0, 1)],
        io[(1, 2)],
        io[(0, 2)],
    ]
}

/// The joint-torque regressor `Y(q, q̇, q̈)` of a payload at the flange of `model`: `Y·φ`
/// ([`payload_parameters`]) is the effort each joint needs (N·m, N) for the arm to carry the
/// payload `φ` at positions `q` (rad, m), velocities `qd` (rad/s, m/s) and accelerations `qdd`
/// (rad/s², m/s²) under the model's gravity, in addition to what the model (with any payload
/// of its own) needs. Writes `model.dof()` rows into `out` and zeroes the rest. No allocation.
pub fn regressor(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    out: &mut Regressor,
) -> Result<(), PayloadError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_input("qdd", qdd, n)?;
    let mut poses = [Isometry3::identity(); MAX_DOF];
    let mut axes = [JointAxis {
        kind: JointKind::Revolute,
        direction: Vector3::zeros(),
        origin: Vector3::zeros(),
    }; MAX_DOF];
    // `q` is checked: the walk cannot fail.
    let flange = link_poses_and_axes(model, q, &mut poses, &mut axes).map_err(|_| {
        PayloadError::NotFinite {
            quantity: "q",
            joint: 0,
            value: f64::NAN,
        }
    })?;
    fill(model, &axes[..n], &flange, qd, qdd, out);
    Ok(())
}

/// [`regressor`] holding still (`q̇ = q̈ = 0`): gravity alone, the effort (N·m, N) per unit of
/// each parameter to hold the payload at positions `q` (rad, m). Only the mass and the first
/// moment's components perpendicular to gravity (in the flange frame) have non-zero columns.
pub fn static_regressor(
    model: &ArmModel,
    q: &[f64],
    out: &mut Regressor,
) -> Result<(), PayloadError> {
    let zero = [0.0; MAX_DOF];
    let n = model.dof().min(q.len());
    regressor(model, q, &zero[..n], &zero[..n], out)
}

/// The regressor from the joints' axes in the base frame (`axes`, one per joint) and the
/// flange pose, the inputs checked.
fn fill(
    model: &ArmModel,
    axes: &[JointAxis],
    flange: &Isometry3<f64>,
    qd: &[f64],
    qdd: &[f64],
    out: &mut Regressor,
) {
    // Spatial velocity and acceleration in base coordinates, the linear parts those of the body
    // point at the base origin (Featherstone 2008, §2.9): each joint adds `S·q̇` to the
    // velocity and `S·q̈ + v_{i−1} ×ₘ S·q̇` to the acceleration (its axis moves with the link
    // before it); gravity enters as the base accelerating upward.
    let (mut w, mut v) = (Vector3::zeros(), Vector3::zeros());
    let (mut dw, mut dv) = (Vector3::zeros(), -model.gravity());
    for ((a, &qdi), &qddi) in axes.iter().zip(qd).zip(qdd) {
        let (s_ang, s_lin) = match a.kind {
            JointKind::Revolute => (a.direction, a.origin.cross(&a.direction)),
            JointKind::Prismatic => (Vector3::zeros(), a.direction),
        };
        let (j_ang, j_lin) = (s_ang * qdi, s_lin * qdi);
        dw += s_ang * qddi + w.cross(&j_ang);
        dv += s_lin * qddi + w.cross(&j_lin) + v.cross(&j_ang);
        w += j_ang;
        v += j_lin;
    }
    // The flange origin's velocity and (classical) acceleration, then all in the flange frame.
    let p = flange.translation.vector;
    let vp = v + w.cross(&p);
    let ap = dv + dw.cross(&p) + w.cross(&vp);
    let r = flange.rotation.to_rotation_matrix();
    let rt = r.matrix().transpose();
    let (w, al, a) = (rt * w, rt * dw, rt * ap);

    // The wrench (force N, moment N·m about the flange origin) per unit of each parameter.
    let mut f = [Vector3::zeros(); PAYLOAD_PARAMETERS];
    let mut m = [Vector3::zeros(); PAYLOAD_PARAMETERS];
    f[0] = a;
    for k in 0..3 {
        let e = Vector3::ith(k, 1.0);
        f[1 + k] = al.cross(&e) + w.cross(&w.cross(&e));
        m[1 + k] = e.cross(&a);
    }
    // I·x for the six second moments in the order Ixx, Iyy, Izz, Ixy, Iyz, Ixz.
    let l = |x: &Vector3<f64>| {
        [
            Vector3::new(x.x, 0.0, 0.0),
            Vector3::new(0.0, x.y, 0.0),
            Vector3::new(0.0, 0.0, x.z),
            Vector3::new(x.y, x.x, 0.0),
            Vector3::new(0.0, x.z, x.y),
            Vector3::new(x.z, 0.0, x.x),
        ]
    };
    let (la, lw) = (l(&al), l(&w));
    for k in 0..6 {
        m[4 + k] = la[k] + w.cross(&lw[k]);
    }

    // τ_j = J_jᵀ·(f, n), the Jacobian's column in the flange frame.
    for (row, axis) in out.iter_mut().zip(axes) {
        let jl = rt * axis.point_velocity(&p);
        let ja = rt * axis.angular_velocity();
        for k in 0..PAYLOAD_PARAMETERS {
            row[k] = jl.dot(&f[k]) + ja.dot(&m[k]);
        }
    }
    for row in out.iter_mut().skip(axes.len()) {
        *row = [0.0; PAYLOAD_PARAMETERS];
    }
}

/// Which of the payload parameters the estimator identifies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ParameterSet {
    /// The first four: mass (kg) and first moment of mass (kg·m), so the centre of mass, the
    /// payload taken as a point mass there: the second moments it then has about the flange
    /// origin, `m·(|c|²·1 − c·cᵀ)` (kg·m²), are predicted from the estimate and taken out of
    /// the measured torques; its inertia about its centre of mass is neglected.
    MassAndCentre,
    /// All ten: with the six second moments about the flange origin (kg·m²).
    Full,
}

impl ParameterSet {
    /// How many parameters: 4 or 10.
    pub fn count(self) -> usize {
        match self {
            ParameterSet::MassAndCentre => 4,
            ParameterSet::Full => PAYLOAD_PARAMETERS,
        }
    }
}

/// How the payload estimator runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PayloadEstimatorOptions {
    /// Which parameters are identified.
    pub parameters: ParameterSet,
    /// Forgetting factor `λ` per update, dimensionless in (0, 1]: data `k` updates old weigh
    /// `λᵏ`, a memory of about `dt/(1 − λ)` s at an update every `dt` s (1: nothing forgotten).
    pub forgetting: f64,
    /// Standard deviation of each joint's measured load torque, N·m (N for a prismatic joint),
    /// in [`SCALE_RANGE`]: the weight of a measurement against the prior, and the scale of the reported
    /// standard deviations.
    pub torque_noise: f64,
    /// Standard deviation of the prior on the mass (kg, in [`SCALE_RANGE`]; the prior's mean is
    /// no payload):
    /// the initial covariance's mass entry is its square, and no forgetting lets the mass's
    /// variance grow past it.
    pub prior_mass_std: f64,
    /// As [`prior_mass_std`](Self::prior_mass_std), for each component of the first moment of
    /// mass `m·c`, kg·m, in [`SCALE_RANGE`].
    pub prior_first_moment_std: f64,
    /// As [`prior_mass_std`](Self::prior_mass_std), for each second moment about the flange
    /// origin, kg·m², in [`SCALE_RANGE`] (used with [`ParameterSet::Full`] only, checked
    /// always).
    pub prior_second_moment_std: f64,
    /// Updates to take before an estimate is reported (with the mass's standard deviation
    /// under [`READY_FRACTION`] of its prior).
    pub min_updates: usize,
}

impl Default for PayloadEstimatorOptions {
    /// Mass and centre of mass; `λ = 0.98` (50 ms of memory at 1 kHz: on the PUMA 560 moving
    /// every joint at 0.5–1.5 Hz, a 2 kg payload swapped for 0.5 kg is followed to 1 % of its
    /// mass and 1 cm of its centre within 0.3 s, while 0.5 N·m of noise on the torques costs
    /// about 0.5 % of the mass and 2 mm of the centre; a `λ` nearer 1 averages noise longer and follows changes more slowly); torques
    /// known to 0.1 N·m; priors of 10 kg, 1 kg·m (10 kg 0.1 m off the flange) and 0.1 kg·m²;
    /// an estimate after 20 updates.
    fn default() -> Self {
        Self {
            parameters: ParameterSet::MassAndCentre,
            forgetting: 0.98,
            torque_noise: 0.1,
            prior_mass_std: 10.0,
            prior_first_moment_std: 1.0,
            prior_second_moment_std: 0.1,
            min_updates: 20,
        }
    }
}

/// Smallest and largest noise (N·m) and prior standard deviations (kg, kg·m, kg·m²) taken: far
/// past the scale of an arm either way, and near enough to one another that the covariance's
/// products stay well inside f64.
pub const SCALE_RANGE: (f64, f64) = (1e-6, 1e6);

/// The options' first setting out of range, named by its field.
fn check_options(o: &PayloadEstimatorOptions) -> Result<(), PayloadError> {
    let invalid = |quantity, value, reason| {
        Err(PayloadError::InvalidOption {
            quantity,
            value,
            reason,
        })
    };
    if !(o.forgetting > 0.0 && o.forgetting <= 1.0) {
        return invalid("forgetting", o.forgetting, "must lie in (0, 1]");
    }
    let (lo, hi) = SCALE_RANGE;
    for (quantity, value, reason) in [
        (
            "torque_noise",
            o.torque_noise,
            "must lie in [1e-6, 1e6] N·m",
        ),
        (
            "prior_mass_std",
            o.prior_mass_std,
            "must lie in [1e-6, 1e6] kg",
        ),
        (
            "prior_first_moment_std",
            o.prior_first_moment_std,
            "must lie in [1e-6, 1e6] kg·m",
        ),
        (
            "prior_second_moment_std",
            o.prior_second_moment_std,
            "must lie in [1e-6, 1e6] kg·m²",
        ),
    ] {
        if !(value >= lo && value <= hi) {
            return invalid(quantity, value, reason);
        }
    }
    Ok(())
}

/// What the estimator has found of the payload. All in the flange frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadEstimate {
    /// Mass, kg (may come out slightly negative when there is no payload).
    pub mass: f64,
    /// Centre of mass, m; zero while the mass is under [`MIN_MASS_FOR_COM`].
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, kg·m², in the order
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]` ([`Inertia::from_components`](crate::arm::Inertia::from_components));
    /// `None` unless the estimator identifies it ([`ParameterSet::Full`]).
    pub inertia: Option<[f64; 6]>,
    /// Standard deviation of the mass, kg, from the covariance: as good as
    /// [`PayloadEstimatorOptions::torque_noise`] is, and with forgetting on the high side
    /// (the covariance of exponentially weighted data taken as if each sample counted once:
    /// about `√(1 + λ)` too large once steady), and blind to model errors (a payload inertia
    /// the four parameters neglect, a lag between the torques and the state).
    pub mass_std: f64,
    /// Standard deviation of each component of the centre of mass, m, from the covariance to
    /// first order; infinite while the mass is under [`MIN_MASS_FOR_COM`].
    pub com_std: [f64; 3],
    /// The parameters `φ` themselves (kg, kg·m, kg·m² about the flange origin; those not
    /// identified zero), as [`payload_parameters`] orders them.
    pub parameters: [f64; PAYLOAD_PARAMETERS],
    /// Updates taken since the start or the last reset.
    pub updates: usize,
}

impl PayloadEstimate {
    /// The estimate as a payload for [`ArmModel::set_payload`] (mass kg, centre of mass m,
    /// inertia about it kg·m², flange frame): the mass clamped at zero, the inertia zero unless
    /// identified. An estimate from poor data may have an inertia that is not physical, which
    /// `set_payload` refuses.
    pub fn to_payload(&self) -> Payload {
        Payload::from_components(
            self.mass.max(0.0),
            self.com,
            self.inertia.unwrap_or([0.0; 6]),
        )
    }
}

/// Recursive least squares with forgetting on the payload parameters (see the
/// [module doc](self)). Allocation-free after construction.
#[derive(Debug, Clone)]
pub struct PayloadEstimator {
    options: PayloadEstimatorOptions,
    /// Parameters identified: 4 or 10.
    k: usize,
    /// The estimate `φ̂` (kg, kg·m, kg·m²).
    theta: [f64; PAYLOAD_PARAMETERS],
    /// Its covariance.
    p: [[f64; PAYLOAD_PARAMETERS]; PAYLOAD_PARAMETERS],
    /// The prior variance of each parameter: the initial covariance's diagonal, and the most
    /// forgetting lets a variance grow to.
    prior: [f64; PAYLOAD_PARAMETERS],
    updates: usize,
}

impl PayloadEstimator {
    /// An estimator with `options`, no payload believed yet; refused, naming the setting, if an
    /// option is out of range (a forgetting factor outside (0, 1] or NaN, a noise or prior
    /// standard deviation outside [`SCALE_RANGE`] or NaN).
    pub fn new(options: PayloadEstimatorOptions) -> Result<Self, PayloadError> {
        check_options(&options)?;
        let mut prior = [0.0; PAYLOAD_PARAMETERS];
        prior[0] = options.prior_mass_std.powi(2);
        prior[1..4].fill(options.prior_first_moment_std.powi(2));
        prior[4..].fill(options.prior_second_moment_std.powi(2));
        let mut e = Self {
            options,
            k: options.parameters.count(),
            theta: [0.0; PAYLOAD_PARAMETERS],
            p: [[0.0; PAYLOAD_PARAMETERS]; PAYLOAD_PARAMETERS],
            prior,
            updates: 0,
        };
        e.reset();
        Ok(e)
    }

    /// The options it runs with.
    pub fn options(&self) -> &PayloadEstimatorOptions {
        &self.options
    }

    /// Forget everything: back to no payload and the prior covariance.
    pub fn reset(&mut self) {
        self.theta = [0.0; PAYLOAD_PARAMETERS];
        self.p = [[0.0; PAYLOAD_PARAMETERS]; PAYLOAD_PARAMETERS];
        for i in 0..self.k {
            self.p[i][i] = self.prior[i];
        }
        self.updates = 0;
    }

    /// Updates taken since the start or the last reset.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// One sample: `rows[j]` the regressor row of joint `j` ([`regressor`]; N·m or N per kg,
    /// kg·m, kg·m²) and `load_torque[j]` the effort (N·m, N) the joint exerts beyond what the
    /// nominal model needs — the payload's share, `Y·φ`. Any number of joints up to
    /// [`MAX_DOF`] (the same each time or not). Every entry of the rows is read (with
    /// [`ParameterSet::MassAndCentre`], the second moments' columns carry the point mass's
    /// prediction).
    ///
    /// Refused with [`PayloadError::NotFinite`] if any entry of the rows or any torque is NaN or
    /// infinite, and with [`PayloadError::Length`] if the counts differ or exceed [`MAX_DOF`]:
    /// the estimate, its covariance and the update count are then left exactly as they were
    /// (a bad sample is skipped, not half taken). No allocation; bounded work.
    pub fn update(
        &mut self,
        rows: &[[f64; PAYLOAD_PARAMETERS]],
        load_torque: &[f64],
    ) -> Result<(), PayloadError> {
        let n = rows.len();
        if n > MAX_DOF {
            return Err(PayloadError::Length {
                what: "regressor rows",
                expected: MAX_DOF,
                got: n,
            });
        }
        check_input("load torque", load_torque, n)?;
        let k = self.k;
        for (index, row) in rows.iter().enumerate() {
            if let Some(&value) = row.iter().find(|v| !v.is_finite()) {
                return Err(PayloadError::NotFinite {
                    quantity: "regressor",
                    joint: index,
                    value,
                });
            }
        }
        let point = self.point_mass_moments();
        self.forget();
        let s2 = self.options.torque_noise * self.options.torque_noise;
        for (y, &z) in rows.iter().zip(load_torque) {
            // the second moments a point mass at the estimated centre has, taken out
            let z = z
                - (4..PAYLOAD_PARAMETERS)
                    .map(|i| y[i] * point[i - 4])
                    .sum::<f64>();
            let mut py = [0.0; PAYLOAD_PARAMETERS];
            let (mut ypy, mut pred) = (0.0, 0.0);
            for i in 0..k {
                py[i] = (0..k).map(|j| self.p[i][j] * y[j]).sum();
                ypy += y[i] * py[i];
                pred += y[i] * self.theta[i];
            }
            let s = s2 + ypy;
            if !(s > 0.0 && s.is_finite()) {
                // only a regressor of ~1e150 and up gets here: such a row says nothing usable
                continue;
            }
            let e = (z - pred) / s;
            for i in 0..k {
                self.theta[i] += py[i] * e;
                for j in i..k {
                    let v = self.p[i][j] - py[i] * py[j] / s;
                    self.p[i][j] = v;
                    self.p[j][i] = v;
                }
            }
        }
        // Rounding must not leave a variance at or below zero: floor it far under the prior.
        for i in 0..k {
            self.p[i][i] = self.p[i][i].max(1e-24 * self.prior[i]);
        }
        self.updates += 1;
        Ok(())
    }

    /// [`update`](Self::update) with the rows computed here: `load_torque` (N·m, N) measured at
    /// positions `q` (rad, m), velocities `qd` (rad/s, m/s) and accelerations `qdd`
    /// (rad/s², m/s²) of `model`'s joints. Refused as [`regressor`] and `update` refuse, the
    /// estimate unchanged. No allocation.
    pub fn update_at(
        &mut self,
        model: &ArmModel,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        load_torque: &[f64],
    ) -> Result<(), PayloadError> {
        let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
        regressor(model, q, qd, qdd, &mut y)?;
        self.update(&y[..model.dof()], load_torque)
    }

    /// With [`ParameterSet::MassAndCentre`], the second moments about the flange origin
    /// (kg·m², in the parameters' order) of a point mass at the estimated centre of mass,
    /// `m·(|c|²·1 − c·cᵀ)`, the centre taken at most [`POINT_MASS_REACH`] from the flange; zero
    /// while the mass is under [`MIN_MASS_FOR_COM`], and with [`ParameterSet::Full`].
    fn point_mass_moments(&self) -> [f64; 6] {
        let m = self.theta[0];
        if self.k == PAYLOAD_PARAMETERS || !(m >= MIN_MASS_FOR_COM) {
            return [0.0; 6];
        }
        let mut c = Vector3::new(self.theta[1], self.theta[2], self.theta[3]) / m;
        let r = c.norm();
        if r > POINT_MASS_REACH {
            c *= POINT_MASS_REACH / r;
        }
        let io = (Matrix3::from_diagonal_element(c.dot(&c)) - c * c.transpose()) * m;
        [
            io[(0, 0)],
            io[(1, 1)],
            io[(2, 2)],
            io[(0, 1)],
            io[(1, 2)],
            io[(0, 2)],
        ]
    }

    /// Divide the covariance by `λ`, each parameter's variance kept at or under its prior.
    fn forget(&mut self) {
        let k = self.k;
        let inv = 1.0 / self.options.forgetting;
        let mut d = [1.0; PAYLOAD_PARAMETERS];
        for i in 0..k {
            let grown = self.p[i][i] * inv;
            if grown > self.prior[i] {
                d[i] = (self.prior[i] / grown).sqrt();
            }
        }
        for i in 0..k {
            for j in 0..k {
                self.p[i][j] *= inv * d[i] * d[j];
            }
        }
    }

    /// The parameters `φ̂` as they stand (kg, kg·m, kg·m² about the flange origin; those not
    /// identified zero), reported or not.
    pub fn parameters(&self) -> [f64; PAYLOAD_PARAMETERS] {
        self.theta
    }

    /// The whole payload the estimate stands for (kg, kg·m, kg·m² about the flange origin):
    /// [`PayloadEstimator::parameters`], with [`ParameterSet::MassAndCentre`] the second moments
    /// of the point mass at the estimated centre that the identification itself assumes.
    pub fn payload_parameters(&self) -> [f64; PAYLOAD_PARAMETERS] {
        let mut phi = self.theta;
        if self.k < PAYLOAD_PARAMETERS {
            phi[4..].copy_from_slice(&self.point_mass_moments());
        }
        phi
    }

    /// The standard deviation of each parameter (kg, kg·m, kg·m²) from the covariance; zero
    /// for those not identified.
    pub fn parameter_std(&self) -> [f64; PAYLOAD_PARAMETERS] {
        core::array::from_fn(|i| if i < self.k { self.p[i][i].sqrt() } else { 0.0 })
    }

    /// Whether [`PayloadEstimator::estimate`] has one to give (the same test, without building it).
    #[inline]
    pub fn ready(&self) -> bool {
        self.updates >= self.options.min_updates
            && self.p[0][0].sqrt() <= READY_FRACTION * self.options.prior_mass_std
    }

    /// The payload found, once the data have said something of it: `None` before
    /// [`PayloadEstimatorOptions::min_updates`] updates, or while the mass's standard
    /// deviation is above [`READY_FRACTION`] of its prior (the arm has not yet moved or held
    /// the payload in a way that tells its weight).
    pub fn estimate(&self) -> Option<PayloadEstimate> {
        if !self.ready() {
            return None;
        }
        let mass_std = self.p[0][0].sqrt();
        let t = &self.theta;
        let m = t[0];
        let (mut com, mut com_std) = ([0.0; 3], [f64::INFINITY; 3]);
        if m >= MIN_MASS_FOR_COM {
            for i in 0..3 {
                com[i] = t[1 + i] / m;
                // c = h/m: ∂c/∂h = 1/m, ∂c/∂m = −c/m.
                let var = (self.p[1 + i][1 + i] - 2.0 * com[i] * self.p[0][1 + i]
                    + com[i] * com[i] * self.p[0][0])
                    / (m * m);
                com_std[i] = var.max(0.0).sqrt();
            }
        }
        let inertia = (self.k == PAYLOAD_PARAMETERS).then(|| {
            // I_c = I_O − m·(|c|²·1 − c·cᵀ) = I_O − (|h|²·1 − h·hᵀ)/m
            let h = Vector3::new(t[1], t[2], t[3]);
            let shift = if m >= MIN_MASS_FOR_COM {
                (Matrix3::from_diagonal_element(h.dot(&h)) - h * h.transpose()) / m
            } else {
                Matrix3::zeros()
            };
            let io = Matrix3::new(t[4], t[7], t[9], t[7], t[5], t[8], t[9], t[8], t[6]);
            let ic = io - shift;
            [
                ic[(0, 0)],
                ic[(1, 1)],
                ic[(2, 2)],
                ic[(0, 1)],
                ic[(1, 2)],
                ic[(0, 2)],
            ]
        });
        Some(PayloadEstimate {
            mass: m,
            com,
            inertia,
            mass_std,
            com_std,
            parameters: self.theta,
            updates: self.updates,
        })
    }
}

#[cfg(test)]
mod tests;
