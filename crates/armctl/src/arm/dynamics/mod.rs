//! Rigid-body dynamics of the arm: inverse dynamics (RNEA), the mass matrix (CRBA), gravity
//! and Coriolis terms, and forward dynamics (ABA, or the Cholesky solve of the mass matrix).
//!
//! The equation of motion is `M(q)·q̈ + C(q, q̇)·q̇ + g(q) = τ`, joint positions `q` in rad (m
//! for prismatic joints), velocities in rad/s (m/s), accelerations in rad/s² (m/s²) and efforts
//! in N·m (N). The payload held at the flange ([`ArmModel::payload`]) is part of the last link
//! and the model's gravity ([`ArmModel::gravity`]) acts on every link. Drive terms (rotor
//! inertia, friction) are not included, except through
//! [`forward_dynamics_with_armature`].
//!
//! Every function takes slices of exactly `model.dof()` entries (the mass matrix `dof²`),
//! checks them, works in fixed scratch space on the stack (no heap allocation, no locks, no
//! I/O: fit for a 1 kHz control loop) and checks its result is finite before returning it.
//! The algorithms follow Featherstone, *Rigid Body Dynamics Algorithms* (2008), in 3-D
//! (rotation, translation) form, each in its own file.

mod aba;
mod crba;
mod rnea;
mod spatial;

#[cfg(test)]
mod tests;

use crate::arm::model::ArmModel;
use crate::linalg::{cholesky, cholesky_solve};
use rnea::Terms;
use spatial::Chain;
pub(crate) use spatial::ChainConst;

/// Why a dynamics computation refused its input.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A slice has the wrong number of entries.
    #[error("{what}: expected {expected} entries, got {got}")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Entries it must have.
        expected: usize,
        /// Entries it has.
        got: usize,
    },
    /// An entry of an input vector, or of a result vector computed from finite inputs (the
    /// model's numbers overflow at this state), is NaN or infinite.
    #[error("joint {joint}: {quantity} is {value}, not a finite number")]
    NotFinite {
        /// Index of the joint (0-based) the value belongs to.
        joint: usize,
        /// Which argument (`"result"` when the inputs were finite but the result is not).
        quantity: &'static str,
        /// The value.
        value: f64,
    },
    /// An entry of the mass matrix computed from finite inputs is NaN or infinite (the model's
    /// numbers overflow at this state).
    #[error("{what}[{row}, {col}] = {value} is not finite")]
    NotFiniteEntry {
        /// Which result (`"mass matrix"`).
        what: &'static str,
        /// Row of the entry: the joint whose effort it is part of (0-based).
        row: usize,
        /// Column of the entry: the joint whose acceleration it multiplies (0-based).
        col: usize,
        /// The value.
        value: f64,
    },
    /// The mass matrix (with any armature) is not positive definite: the joint named has no
    /// inertia left to accelerate once the joints before it are accounted for (ABA counts from
    /// the tip, the Cholesky route from the base), so forward dynamics has no unique answer.
    #[error("joint {joint}: the mass matrix is singular there (no inertia to accelerate)")]
    Singular {
        /// Index of the joint (0-based) at which the factorisation broke down.
        joint: usize,
    },
}

#[inline]
fn check_len(what: &'static str, s: &[f64], expected: usize) -> Result<(), DynamicsError> {
    if s.len() != expected {
        return Err(DynamicsError::Length {
            what,
            expected,
            got: s.len(),
        });
    }
    Ok(())
}

#[inline]
fn check_input(what: &'static str, s: &[f64], n: usize) -> Result<(), DynamicsError> {
    check_len(what, s, n)?;
    check_finite(what, s)
}

#[inline]
fn check_finite(what: &'static str, s: &[f64]) -> Result<(), DynamicsError> {
    for (joint, &value) in s.iter().enumerate() {
        if !value.is_finite() {
            return Err(DynamicsError::NotFinite {
                quantity: what,
                joint,
                value,
            });
        }
    }
    Ok(())
}

/// Joint efforts `τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q)` (N·m or N), by the recursive Newton–Euler
/// algorithm: what the joints must exert for the arm (with its payload, under its gravity) to
/// have accelerations `qdd` (rad/s², m/s²) at positions `q` (rad, m) and velocities `qd`
/// (rad/s, m/s). Rigid-body terms only: no rotor inertia or friction.
pub fn inverse_dynamics(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_input("qdd", qdd, n)?;
    check_len("tau", tau, n)?;
    let chain = Chain::new(model, q);
    rnea::rnea(
        &chain,
        &Terms {
            qd: Some(qd),
            qdd: Some(qdd),
            gravity: Some(model.gravity()),
            external: None,
        },
        tau,
    );
    check_finite("result", tau)
}

/// As [`inverse_dynamics`], with wrenches the environment applies to the links (drag, contact,
/// a hand pushing): `external[i] = [fx, fy, fz, nx, ny, nz]` acts on link `i` (the body joint
/// `i` moves; the payload belongs to the last), force in N and moment in N·m about the origin
/// of that link's frame, both in base-frame axes. The result is the effort the joints must
/// exert given those wrenches, `τ = M·q̈ + C·q̇ + g − Σ Jᵢᵀ·wᵢ`.
pub fn inverse_dynamics_with_external_forces(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    external: &[[f64; 6]],
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_input("qdd", qdd, n)?;
    check_len("tau", tau, n)?;
    if external.len() != n {
        return Err(DynamicsError::Length {
            what: "external",
            expected: n,
            got: external.len(),
        });
    }
    for (joint, w) in external.iter().enumerate() {
        if let Some(&value) = w.iter().find(|v| !v.is_finite()) {
            return Err(DynamicsError::NotFinite {
                quantity: "external",
                joint,
                value,
            });
        }
    }
    let chain = Chain::new(model, q);
    rnea::rnea(
        &chain,
        &Terms {
            qd: Some(qd),
            qdd: Some(qdd),
            gravity: Some(model.gravity()),
            external: Some(external),
        },
        tau,
    );
    check_finite("result", tau)
}

/// The joint-space mass matrix `M(q)` at positions `q` (rad, m), by the composite-rigid-body
/// algorithm, written row-major and full (symmetric) into `m` (`dof²` entries; kg·m² between
/// revolute joints, kg·m between a revolute and a prismatic one, kg between prismatic ones).
/// Rigid-body terms and payload only: add [`Drive::armature`](crate::arm::Drive::armature) to
/// the diagonal for the rotors.
pub fn mass_matrix(model: &ArmModel, q: &[f64], m: &mut [f64]) -> Result<(), DynamicsError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_len("m", m, n * n)?;
    let chain = Chain::new(model, q);
    crba::crba(&chain, m, n);
    check_matrix_finite("mass matrix", m, n, n)
}

/// The mass matrix `M(q)` and the bias efforts `C(q, q̇)·q̇ + g(q)` together (what the joints
/// must exert for zero acceleration), as [`mass_matrix`] and [`inverse_dynamics`] with
/// `qdd = 0` give them, with the arm's configuration (every joint's transform) built once and
/// shared by both algorithms. `m` takes `dof²` entries, row-major and full; `bias` takes `dof`.
/// The results equal those of the two separate calls.
pub fn mass_matrix_and_bias(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    m: &mut [f64],
    bias: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    check_len("m", m, n * n)?;
    mass_matrix_and_bias_strided(model, q, qd, m, n, bias)
}

/// As [`mass_matrix_and_bias`], the mass matrix written with row stride `stride` (≥ `dof`)
/// into `m` (at least `(dof − 1)·stride + dof` entries); only its leading `dof×dof` block is
/// written and checked.
pub(crate) fn mass_matrix_and_bias_strided(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    m: &mut [f64],
    stride: usize,
    bias: &mut [f64],
) -> Result<(), DynamicsError> {
    mass_matrix_and_bias_from(model, &ChainConst::new(model), q, qd, m, stride, bias)
}

/// As [`mass_matrix_and_bias_strided`], with `c` the position-independent parts of `model`'s
/// chain ([`ChainConst::new`]; the caller keeps them in step with the model and its payload).
pub(crate) fn mass_matrix_and_bias_from(
    model: &ArmModel,
    c: &ChainConst,
    q: &[f64],
    qd: &[f64],
    m: &mut [f64],
    stride: usize,
    bias: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    debug_assert_eq!(c.dof(), n);
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_len("bias", bias, n)?;
    debug_assert!(stride >= n && m.len() + stride >= n * stride + n);
    let chain = Chain::from_const(c, q);
    crba::crba(&chain, m, stride);
    rnea::rnea(
        &chain,
        &Terms {
            qd: Some(qd),
            qdd: None,
            gravity: Some(model.gravity()),
            external: None,
        },
        bias,
    );
    check_matrix_finite("mass matrix", m, n, stride)?;
    check_finite("result", bias)
}

/// As [`inverse_dynamics`], from the position-independent parts `c` of `model`'s chain
/// ([`ChainConst::new`], kept in step with the model by the caller): the same numbers, without
/// rebuilding the constants (for a caller in the 1 kHz path). With `gravity_out`, the gravity
/// efforts at `q` too, on the same chain (as [`gravity`] gives them).
pub(crate) fn inverse_dynamics_from(
    model: &ArmModel,
    c: &ChainConst,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
    gravity_out: Option<&mut [f64]>,
) -> Result<(), DynamicsError> {
    let n = model.dof();
    debug_assert_eq!(c.dof(), n);
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_input("qdd", qdd, n)?;
    check_len("tau", tau, n)?;
    let chain = Chain::from_const(c, q);
    rnea::rnea(
        &chain,
        &Terms {
            qd: Some(qd),
            qdd: Some(qdd),
            gravity: Some(model.gravity()),
            external: None,
        },
        tau,
    );
    check_finite("result", tau)?;
    if let Some(g) = gravity_out {
        check_len("gravity", g, n)?;
        rnea::rnea(
            &chain,
            &Terms {
                qd: None,
                qdd: None,
                gravity: Some(model.gravity()),
                external: None,
            },
            g,
        );
        check_finite("result", g)?;
    }
    Ok(())
}

/// As [`mass_matrix`], from the position-independent parts `c` of `model`'s chain: the same
/// numbers, without rebuilding the constants.
pub(crate) fn mass_matrix_from(
    model: &ArmModel,
    c: &ChainConst,
    q: &[f64],
    m: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    debug_assert_eq!(c.dof(), n);
    check_input("q", q, n)?;
    check_len("m", m, n * n)?;
    let chain = Chain::from_const(c, q);
    crba::crba(&chain, m, n);
    check_matrix_finite("mass matrix", m, n, n)
}

/// The gravity efforts `g(q)` (N·m, N) at positions `q` (rad, m): what the joints must exert
/// to hold the arm and its payload still against the model's gravity.
pub fn gravity(model: &ArmModel, q: &[f64], tau: &mut [f64]) -> Result<(), DynamicsError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_len("tau", tau, n)?;
    let chain = Chain::new(model, q);
    rnea::rnea(
        &chain,
        &Terms {
            qd: None,
            qdd: None,
            gravity: Some(model.gravity()),
            external: None,
        },
        tau,
    );
    check_finite("result", tau)
}

/// The Coriolis and centrifugal efforts `C(q, q̇)·q̇` (N·m, N) at positions `q` (rad, m) and
/// velocities `qd` (rad/s, m/s), without gravity.
pub fn coriolis(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_len("tau", tau, n)?;
    let chain = Chain::new(model, q);
    rnea::rnea(
        &chain,
        &Terms {
            qd: Some(qd),
            qdd: None,
            gravity: None,
            external: None,
        },
        tau,
    );
    check_finite("result", tau)
}

/// The first non-finite entry of the leading `n×n` block of `m` (row stride `stride`), by row
/// and column.
#[inline]
fn check_matrix_finite(
    what: &'static str,
    m: &[f64],
    n: usize,
    stride: usize,
) -> Result<(), DynamicsError> {
    for row in 0..n {
        for col in 0..n {
            let value = m[row * stride + col];
            if !value.is_finite() {
                return Err(DynamicsError::NotFiniteEntry {
                    what,
                    row,
                    col,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn check_forward(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &[f64],
) -> Result<usize, DynamicsError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_input("tau", tau, n)?;
    check_len("qdd", qdd, n)?;
    Ok(n)
}

fn check_armature(armature: &[f64], n: usize) -> Result<(), DynamicsError> {
    check_input("armature", armature, n)
}

/// Joint accelerations `q̈` (rad/s², m/s²) of the rigid arm under efforts `tau` (N·m, N) at
/// positions `q` (rad, m) and velocities `qd` (rad/s, m/s): the solution of
/// `M(q)·q̈ = τ − C(q, q̇)·q̇ − g(q)`.
///
/// Of the two routes, [`forward_dynamics_cholesky`] (mass matrix, bias efforts, Cholesky
/// solve) is about 12 % faster than [`forward_dynamics_aba`] for the six-joint PUMA 560
/// (measured interleaved in `benches/dynamics.rs`), so it is the one used; both give the same
/// answer to rounding. ABA's advantage is its linear cost, which shows only for longer chains.
pub fn forward_dynamics(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    forward_dynamics_cholesky(model, q, qd, tau, qdd)
}

/// As [`forward_dynamics`], with the drives' rotor inertia seen at each joint (`armature`,
/// kg·m² or kg, ≥ 0; see [`Drive::armature`](crate::arm::Drive::armature)) added to the
/// diagonal of the mass matrix: `(M(q) + diag(armature))·q̈ = τ − C(q, q̇)·q̇ − g(q)`. By the
/// Cholesky route, the faster for six joints (see [`forward_dynamics`]); the ABA route is
/// [`forward_dynamics_aba_with_armature`].
pub fn forward_dynamics_with_armature(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    armature: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    forward_dynamics_cholesky_with_armature(model, q, qd, tau, armature, qdd)
}

/// As [`forward_dynamics_with_armature`], by the articulated-body algorithm.
pub fn forward_dynamics_aba_with_armature(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    armature: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = check_forward(model, q, qd, tau, qdd)?;
    check_armature(armature, n)?;
    let chain = Chain::new(model, q);
    aba::aba(&chain, qd, tau, Some(armature), model.gravity(), qdd)?;
    check_finite("result", qdd)
}

/// Forward dynamics (units as [`forward_dynamics`]) by the articulated-body algorithm.
pub fn forward_dynamics_aba(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    check_forward(model, q, qd, tau, qdd)?;
    let chain = Chain::new(model, q);
    aba::aba(&chain, qd, tau, None, model.gravity(), qdd)?;
    check_finite("result", qdd)
}

/// Forward dynamics (units as [`forward_dynamics`]) by building the mass matrix (CRBA) and the
/// bias efforts `C·q̇ + g` (RNEA at zero acceleration) and solving with an in-place Cholesky
/// factorisation on the stack.
pub fn forward_dynamics_cholesky(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    check_forward(model, q, qd, tau, qdd)?;
    cholesky_route(model, q, qd, tau, None, qdd)
}

/// As [`forward_dynamics_with_armature`], by the Cholesky route.
pub fn forward_dynamics_cholesky_with_armature(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    armature: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = check_forward(model, q, qd, tau, qdd)?;
    check_armature(armature, n)?;
    cholesky_route(model, q, qd, tau, Some(armature), qdd)
}

fn cholesky_route(
    model: &ArmModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    armature: Option<&[f64]>,
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    const MAX: usize = crate::MAX_DOF;
    let n = model.dof();
    let chain = Chain::new(model, q);
    let mut m = [0.0; MAX * MAX];
    crba::crba(&chain, &mut m, MAX);
    if let Some(a) = armature {
        for i in 0..n {
            m[i * MAX + i] += a[i];
        }
    }
    let mut bias = [0.0; MAX];
    rnea::rnea(
        &chain,
        &Terms {
            qd: Some(qd),
            qdd: None,
            gravity: Some(model.gravity()),
            external: None,
        },
        &mut bias,
    );
    cholesky(&mut m, n, MAX).map_err(|e| DynamicsError::Singular { joint: e.pivot })?;
    for i in 0..n {
        qdd[i] = tau[i] - bias[i];
    }
    cholesky_solve(&m, n, MAX, qdd);
    check_finite("result", qdd)
}

impl ArmModel {
    /// [`inverse_dynamics`] of this arm.
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<(), DynamicsError> {
        inverse_dynamics(self, q, qd, qdd, tau)
    }

    /// [`mass_matrix`] of this arm.
    pub fn mass_matrix(&self, q: &[f64], m: &mut [f64]) -> Result<(), DynamicsError> {
        mass_matrix(self, q, m)
    }

    /// [`gravity`] efforts of this arm (named so as not to clash with [`ArmModel::gravity`],
    /// the gravity vector).
    pub fn gravity_efforts(&self, q: &[f64], tau: &mut [f64]) -> Result<(), DynamicsError> {
        gravity(self, q, tau)
    }

    /// [`coriolis`] efforts of this arm.
    pub fn coriolis(&self, q: &[f64], qd: &[f64], tau: &mut [f64]) -> Result<(), DynamicsError> {
        coriolis(self, q, qd, tau)
    }

    /// [`forward_dynamics`] of this arm.
    pub fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        forward_dynamics(self, q, qd, tau, qdd)
    }

    /// [`forward_dynamics_with_armature`] of this arm.
    pub fn forward_dynamics_with_armature(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        armature: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        forward_dynamics_with_armature(self, q, qd, tau, armature, qdd)
    }

    /// Each drive's rotor inertia seen at its joint ([`Drive::armature`](crate::arm::Drive::armature),
    /// kg·m² or kg), for [`forward_dynamics_with_armature`]; fills `out[..dof]`.
    pub fn armature(&self, out: &mut [f64]) -> Result<(), DynamicsError> {
        check_len("out", out, self.dof())?;
        for (o, j) in out.iter_mut().zip(self.joints()) {
            *o = j.drive.armature();
        }
        Ok(())
    }
}
