//! Python bindings of `armctl::arm`: the `Arm` class (models and kinematics). The dynamics
//! methods of `Arm` live in `dynamics.rs`.

use armctl::arm::ArmModel;
use pyo3::prelude::*;

/// An arm model: kinematics and rigid-body dynamics. SI units throughout (m, rad, kg, N·m).
#[pyclass(module = "armctl")]
pub struct Arm {
    pub model: ArmModel,
}

#[pymethods]
impl Arm {
    /// The PUMA 560 (Corke's toolbox parameters).
    #[staticmethod]
    fn puma560() -> Self {
        Self { model: ArmModel::puma560() }
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Arm>()?;
    Ok(())
}
