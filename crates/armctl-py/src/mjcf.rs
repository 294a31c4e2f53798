//! Python binding of `armctl::arm::mjcf`: `to_mjcf`, the arm as a MuJoCo model (what
//! `armctl.mujoco.to_mjcf` calls).

use crate::arm::Arm;
use crate::errors::{self, guard};
use crate::sim::payload_tuple;
use armctl::arm::mjcf::{to_mjcf_with, MjcfOptions};
use armctl::arm::Payload;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt};

/// The MJCF document (a str) of `arm` with the load `payload` at the flange: `(mass kg, (cx, cy,
/// cz) m, inertia)` in the flange frame, the inertia as `(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)` or a
/// 3×3 matrix (kg·m²), or a bare mass (kg, a point at the flange); None writes the arm's own
/// payload (if any). `repair_inertia`: raise the smallest principal moment of a link whose
/// inertia MuJoCo cannot hold (else `ModelError`); `timestep`: MuJoCo's, s. See the Rust docs
/// of `armctl::arm::mjcf` for what goes where.
#[pyfunction]
#[pyo3(signature = (arm, payload=None, *, repair_inertia=false, timestep=1e-3))]
fn to_mjcf(
    py: Python<'_>,
    arm: PyRef<'_, Arm>,
    payload: Option<&Bound<'_, PyAny>>,
    repair_inertia: bool,
    timestep: f64,
) -> PyResult<String> {
    let load = match payload.filter(|p| !p.is_none()) {
        None => None,
        Some(p)
            if (p.is_instance_of::<PyFloat>() || p.is_instance_of::<PyInt>())
                && !p.is_instance_of::<PyBool>() =>
        {
            Some(Payload::from_components(
                p.extract::<f64>()?,
                [0.0; 3],
                [0.0; 6],
            ))
        }
        Some(p) => Some(payload_tuple(p).inspect_err(|e| {
            if e.is_instance_of::<errors::Error>(py) {
                let _ = e.value(py).setattr("setting", "payload");
            }
        })?),
    };
    let options = MjcfOptions {
        repair_inertia,
        timestep,
    };
    guard(|| to_mjcf_with(&arm.model, load.as_ref(), &options).map_err(|e| errors::mjcf(py, e)))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(to_mjcf, m)?)?;
    Ok(())
}
