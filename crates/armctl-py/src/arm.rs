//! Python bindings of `armctl::arm`: the `Arm` class (models and kinematics). The dynamics
//! methods of `Arm` live in `dynamics.rs`.

use crate::convert::{self, Expect};
use crate::errors::{self, guard, Domain};
use armctl::arm::ik;
use armctl::arm::{flange_pose, jacobian, link_poses, ArmModel, Inertia};
use armctl::nalgebra::Isometry3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

fn matrix4(t: &Isometry3<f64>) -> Vec<Vec<f64>> {
    convert::homogeneous(t).iter().map(|r| r.to_vec()).collect()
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
        Self {
            model: ArmModel::puma560(),
        }
    }

    /// The PUMA 560 in modified DH (Armstrong, Khatib & Burdick 1986).
    #[staticmethod]
    fn puma560_modified() -> Self {
        Self {
            model: ArmModel::puma560_modified(),
        }
    }

    /// The paper's arm, Scheinman's MIT-AI VICARM, as reconstructed (see the Rust docs).
    #[staticmethod]
    fn vicarm() -> Self {
        Self {
            model: ArmModel::vicarm(),
        }
    }

    /// Scheinman's Stanford arm (RRPRRR; Corke's toolbox parameters).
    #[staticmethod]
    fn stanford() -> Self {
        Self {
            model: ArmModel::stanford(),
        }
    }

    /// Load a URDF file: the chain from the root link to `tip_link` (the single leaf if None).
    /// Raises `armctl.FileError` (an `OSError`) where the file cannot be read, as every reader
    /// of armctl's does, and `armctl.ModelError` naming the element at fault.
    #[staticmethod]
    #[pyo3(signature = (path, tip_link=None))]
    fn from_urdf(
        py: Python<'_>,
        path: std::path::PathBuf,
        tip_link: Option<String>,
    ) -> PyResult<Self> {
        let xml = std::fs::read_to_string(&path).map_err(|e| errors::file(py, &path, &e))?;
        guard(|| {
            ArmModel::from_urdf_str_with_tip(&xml, tip_link.as_deref())
                .map(|model| Self { model })
                .map_err(|e| errors::model(py, e))
        })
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
        let rows: Vec<Vec<f64>> = self
            .model
            .joints()
            .iter()
            .map(|j| vec![j.min_position, j.max_position])
            .collect();
        PyArray2::from_vec2(py, &rows).expect("rows of two")
    }

    /// Pose of the flange (or of the named `frame`, see `frames`) in the base frame for joint
    /// positions `q` (rad, m for a prismatic joint; one per joint): a 4×4 homogeneous float
    /// array (translation in m). Raises `KinematicsError` naming the joint, or with
    /// `.setting == "frame"` for a frame the arm does not have.
    #[pyo3(signature = (q, frame=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = convert::vector(q, "q", Expect::Arm(self.model.dof()), Domain::Kinematics)?;
        let t = guard(|| {
            match frame {
                None => flange_pose(&self.model, &q),
                Some(f) => armctl::arm::frame_pose(&self.model, &q, f),
            }
            .map_err(|e| errors::kinematics(py, e))
        })?;
        Ok(PyArray2::from_vec2(py, &matrix4(&t)).expect("4×4"))
    }

    /// The named frames fixed to the arm (a URDF's links: a `flange`, a `tool0`, a camera…),
    /// as a list of names; `fk`, `jacobian` and `Controller.move_to_pose` take one as `frame`.
    /// The built-in arms have none (`"flange"` always names the flange).
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The URDF joints that are not joints of this model: moving joints of branches off the
    /// chain (a gripper's fingers), locked at zero and their links' mass lumped into the link
    /// they hang from.
    #[getter]
    fn locked_joints(&self) -> Vec<String> {
        self.model.locked_joints().to_vec()
    }

    /// Pose of every joint's moving frame in the base frame at positions `q` (rad, m): a
    /// `(dof, 4, 4)` float array (translations in m).
    fn link_poses<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let q = convert::vector(q, "q", Expect::Arm(self.model.dof()), Domain::Kinematics)?;
        let mut poses = vec![Isometry3::identity(); self.model.dof()];
        guard(|| link_poses(&self.model, &q, &mut poses).map_err(|e| errors::kinematics(py, e)))?;
        let all: Vec<Vec<Vec<f64>>> = poses.iter().map(matrix4).collect();
        Ok(PyArray3::from_vec3(py, &all).expect("n×4×4"))
    }

    /// Geometric Jacobian of the flange (or of the named `frame`'s origin) in the base frame at
    /// positions `q` (rad, m): a `(6, dof)` float array, rows vx, vy, vz (m/s) then ωx, ωy, ωz
    /// (rad/s) per unit joint velocity (rad/s, m/s); joints after the one carrying the frame
    /// have zero columns.
    #[pyo3(signature = (q, frame=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = convert::vector(q, "q", Expect::Arm(self.model.dof()), Domain::Kinematics)?;
        let j = guard(|| {
            match frame {
                None => jacobian(&self.model, &q),
                Some(f) => armctl::arm::frame_jacobian(&self.model, &q, f),
            }
            .map_err(|e| errors::kinematics(py, e))
        })?;
        let rows: Vec<Vec<f64>> = (0..6).map(|r| j.row(r).iter().copied().collect()).collect();
        Ok(PyArray2::from_vec2(py, &rows).expect("6×n"))
    }

    /// Inverse kinematics for the flange pose `pose` (base frame: a 4×4 homogeneous matrix,
    /// translation in m, or `(position (3,) m, quaternion (w, x, y, z))`), as the core's
    /// `arm::ik::solve` chooses: for PUMA-class arms (six revolute joints, spherical wrist)
    /// every closed-form solution within the joint ranges, nearest `near` (rad) first when
    /// given, each as `(q, label)` with `q` a float array (rad) and `label` like
    /// "right-up-noflip"; otherwise damped least squares from `near` (or mid-range), one
    /// solution labelled "dls". Raises `IkError` (a `KinematicsError`) when there is none, and
    /// `KinematicsError` for a bad pose or `near`. The keyword `t=` (the earlier name; `t` is
    /// time everywhere else) still works, with a `DeprecationWarning`.
    #[pyo3(signature = (pose=None, near=None, *, t=None))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        pose: Option<&Bound<'py, PyAny>>,
        near: Option<&Bound<'py, PyAny>>,
        t: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Vec<(Bound<'py, PyArray1<f64>>, String)>> {
        let pose = match (pose, t) {
            (Some(p), None) => p,
            (None, Some(t)) => {
                PyErr::warn(
                    py,
                    &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
                    c"Arm.ik(t=...) is deprecated: the pose is `pose=`",
                    1,
                )?;
                t
            }
            (Some(_), Some(_)) => {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "Arm.ik takes the pose once: `pose=` (or the deprecated `t=`), not both",
                ))
            }
            (None, None) => {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "Arm.ik needs the pose: Arm.ik(pose, near=None)",
                ))
            }
        };
        let target = convert::pose(pose, "pose", Domain::Kinematics)?;
        let near = convert::optional_vector(
            near,
            "near",
            Expect::Arm(self.model.dof()),
            Domain::Kinematics,
        )?;
        let sols = guard(|| {
            ik::solve(&self.model, &target, near.as_ref().map(|v| v.as_slice()))
                .map_err(|e| errors::ik(py, e))
        })?;
        Ok(sols
            .iter()
            .map(|s| (PyArray1::from_slice(py, &s.q), s.to_string()))
            .collect())
    }

    /// Attach a load at the flange: `mass` (kg), `com` (3-vector, m) and `inertia` about the
    /// centre of mass (kg·m²) in the flange frame, either as a symmetric 3×3 matrix or as the
    /// six components `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`. Replaces any earlier payload. Raises
    /// `ModelError`.
    fn set_payload(
        &mut self,
        py: Python<'_>,
        mass: f64,
        com: &Bound<'_, PyAny>,
        inertia: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let com = convert::fixed::<3>(com, "com", Domain::Model)?;
        let i = convert::inertia(inertia, "inertia", Domain::Model)?;
        guard(|| {
            self.model
                .set_payload(Inertia::from_components(mass, com, i))
                .map_err(|e| errors::model(py, e))
        })
    }

    /// Replace the mass properties of the link joint `joint` (from 0) moves: `mass` (kg), `com`
    /// (3-vector, m) and `inertia` about the centre of mass (kg·m²; a symmetric 3×3 matrix or
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`), in the joint's moving frame (as `link_inertias()`
    /// gives them). Raises `ModelError` naming the joint, the arm left as it was.
    fn set_link(
        &mut self,
        py: Python<'_>,
        joint: usize,
        mass: f64,
        com: &Bound<'_, PyAny>,
        inertia: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let com = convert::fixed::<3>(com, "com", Domain::Model)?;
        let i = convert::inertia(inertia, "inertia", Domain::Model)?;
        guard(|| {
            self.model
                .set_link(joint, Inertia::from_components(mass, com, i))
                .map_err(|e| errors::model(py, e))
        })
    }

    /// `Arm('vicarm', dof=6)`: the model's name and joint count.
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Arm({}, dof={})",
            convert::py_repr(py, self.model.name.as_str()),
            self.model.dof()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Arm>()?;
    Ok(())
}
