//! Python bindings of `armctl::arm`: the `Arm` class (models and kinematics). The dynamics
//! methods of `Arm` live in `dynamics.rs`.

use armctl::arm::ik;
use armctl::arm::{flange_pose, jacobian, link_poses, ArmModel, IkError as CoreIkError, Inertia};
use armctl::nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(armctl, ModelError, PyValueError, "An arm model could not be built or changed (bad URDF, bad parameter).");
create_exception!(armctl, IkError, PyValueError, "Inverse kinematics has no answer (out of reach, out of range, no convergence).");

fn model_err(e: impl std::fmt::Display) -> PyErr {
    ModelError::new_err(e.to_string())
}

fn ik_err(e: impl std::fmt::Display) -> PyErr {
    IkError::new_err(e.to_string())
}

fn matrix4(t: &Isometry3<f64>) -> Vec<Vec<f64>> {
    let m = t.to_homogeneous();
    (0..4).map(|r| (0..4).map(|c| m[(r, c)]).collect()).collect()
}

/// A 4×4 homogeneous transform from Python rows; its rotation part must be orthonormal
/// (to 1e-9) and its last row `[0, 0, 0, 1]`.
fn isometry(rows: &[Vec<f64>]) -> PyResult<Isometry3<f64>> {
    if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
        return Err(PyValueError::new_err("T must be a 4×4 matrix"));
    }
    let m = Matrix4::from_fn(|r, c| rows[r][c]);
    if m.iter().any(|v| !v.is_finite()) {
        return Err(PyValueError::new_err("T must be finite"));
    }
    let last = m.row(3);
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-12 {
        return Err(PyValueError::new_err("T's last row must be [0, 0, 0, 1]"));
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    if (r.transpose() * r - Matrix3::identity()).abs().max() > 1e-9 || r.determinant() < 0.0 {
        return Err(PyValueError::new_err("T's rotation part must be a rotation matrix (orthonormal, det +1, to 1e-9)"));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), rot))
}

/// An arm model: kinematics and rigid-body dynamics. SI units throughout (m, rad, kg, N·m).
#[pyclass(module = "armctl")]
pub struct Arm {
    pub model: ArmModel,
}

#[pymethods]
impl Arm {
    /// The PUMA 560 (Corke's toolbox parameters, standard DH).
    #[staticmethod]
    fn puma560() -> Self {
        Self { model: ArmModel::puma560() }
    }

    /// The PUMA 560 in modified DH (Armstrong, Khatib & Burdick 1986).
    #[staticmethod]
    fn puma560_modified() -> Self {
        Self { model: ArmModel::puma560_modified() }
    }

    /// The paper's arm, Scheinman's MIT-AI VICARM, as reconstructed (see the Rust docs).
    #[staticmethod]
    fn vicarm() -> Self {
        Self { model: ArmModel::vicarm() }
    }

    /// Scheinman's Stanford arm (RRPRRR; Corke's toolbox parameters).
    #[staticmethod]
    fn stanford() -> Self {
        Self { model: ArmModel::stanford() }
    }

    /// Load a URDF file: the chain from the root link to `tip_link` (the single leaf if None).
    /// Raises `armctl.ModelError` naming the element at fault.
    #[staticmethod]
    #[pyo3(signature = (path, tip_link=None))]
    fn from_urdf(path: std::path::PathBuf, tip_link: Option<String>) -> PyResult<Self> {
        ArmModel::from_urdf_file_with_tip(path, tip_link.as_deref()).map(|model| Self { model }).map_err(model_err)
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// Joint ranges as an (n, 2) array of [min, max], rad (m for prismatic joints); ±inf for none.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<Vec<f64>> = self.model.joints().iter().map(|j| vec![j.min_position, j.max_position]).collect();
        PyArray2::from_vec2(py, &rows).expect("rows of two")
    }

    /// Pose of the flange in the base frame for joint positions q (rad or m): a 4×4 array
    /// (translation in m).
    fn fk<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t = flange_pose(&self.model, &q).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyArray2::from_vec2(py, &matrix4(&t)).expect("4×4"))
    }

    /// Pose of every joint's moving frame in the base frame: an (n, 4, 4) array.
    fn link_poses<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let mut poses = vec![Isometry3::identity(); self.model.dof()];
        link_poses(&self.model, &q, &mut poses).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let all: Vec<Vec<Vec<f64>>> = poses.iter().map(matrix4).collect();
        Ok(PyArray3::from_vec3(py, &all).expect("n×4×4"))
    }

    /// Geometric Jacobian of the flange in the base frame: a 6×n array, rows vx, vy, vz (m/s)
    /// then ωx, ωy, ωz (rad/s) per unit joint velocity.
    fn jacobian<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let j = jacobian(&self.model, &q).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let rows: Vec<Vec<f64>> = (0..6).map(|r| j.row(r).iter().copied().collect()).collect();
        Ok(PyArray2::from_vec2(py, &rows).expect("6×n"))
    }

    /// Inverse kinematics for the 4×4 flange pose T (base frame, m), as the core's
    /// `arm::ik::solve` chooses: for PUMA-class arms (six revolute joints, spherical wrist)
    /// every closed-form solution within the joint ranges, nearest `near` first when given, each
    /// as (q, label) with label like "right-up-noflip"; otherwise damped least squares from
    /// `near` (or mid-range), one solution labelled "dls". Raises `armctl.IkError` when there
    /// is none.
    #[pyo3(signature = (t, near=None))]
    fn ik<'py>(&self, py: Python<'py>, t: Vec<Vec<f64>>, near: Option<Vec<f64>>) -> PyResult<Vec<(Bound<'py, PyArray1<f64>>, String)>> {
        let target = isometry(&t)?;
        let sols = ik::solve(&self.model, &target, near.as_deref()).map_err(|e| match e {
            CoreIkError::Argument(a) => PyValueError::new_err(a.to_string()),
            other => ik_err(other),
        })?;
        Ok(sols.iter().map(|s| (PyArray1::from_slice(py, &s.q), s.to_string())).collect())
    }

    /// Attach a load at the flange: mass (kg), com (3-vector, m) and inertia about the centre of
    /// mass (kg·m²) in the flange frame, either as a 3×3 matrix or as the six components
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`. Replaces any earlier payload.
    fn set_payload(&mut self, mass: f64, com: Vec<f64>, inertia: &Bound<'_, PyAny>) -> PyResult<()> {
        if com.len() != 3 {
            return Err(PyValueError::new_err("com must have 3 entries"));
        }
        let com = [com[0], com[1], com[2]];
        let p = if let Ok(rows) = inertia.extract::<Vec<Vec<f64>>>() {
            if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
                return Err(PyValueError::new_err("inertia must be 3×3 or six components"));
            }
            Inertia { mass, com: Vector3::from(com), inertia: Matrix3::from_fn(|r, c| rows[r][c]) }
        } else if let Ok(i) = inertia.extract::<Vec<f64>>() {
            let i: [f64; 6] = i.try_into().map_err(|_| PyValueError::new_err("inertia must be 3×3 or six components"))?;
            Inertia::from_components(mass, com, i)
        } else {
            return Err(PyValueError::new_err("inertia must be 3×3 or six components"));
        };
        self.model.set_payload(p).map_err(model_err)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Arm>()?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("IkError", m.py().get_type::<IkError>())?;
    Ok(())
}
