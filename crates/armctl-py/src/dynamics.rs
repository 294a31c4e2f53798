//! Python bindings of `armctl::arm` rigid-body dynamics, as methods of `Arm`, and the model's
//! description as arrays (so other libraries can rebuild the same arm and compare).

use crate::arm::Arm;
use armctl::arm::dynamics::{self, DynamicsError};
use armctl::arm::{Inertia, JointKind};
use armctl::nalgebra::Isometry3;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

const MAX: usize = armctl::MAX_DOF;

/// Mass properties as Python sees them: `(mass, com (3,), inertia about the com (3, 3))`.
type InertiaTuple<'py> = (f64, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

fn err(e: DynamicsError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A joint vector from Python (a 1-D float array or any sequence of numbers), copied into a
/// fixed buffer. Its length is checked by the core, which names the argument.
fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<([f64; MAX], usize)> {
    let mut buf = [0.0; MAX];
    let mut put = |it: &mut dyn Iterator<Item = f64>, len: usize| -> PyResult<usize> {
        if len > MAX {
            return Err(PyValueError::new_err(format!("{what}: at most {MAX} entries, got {len}")));
        }
        for (b, v) in buf.iter_mut().zip(it) {
            *b = v;
        }
        Ok(len)
    };
    let len = if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        let view = a.as_array();
        put(&mut view.iter().copied(), view.len())?
    } else {
        let v: Vec<f64> = obj.extract().map_err(|_| PyValueError::new_err(format!("{what}: expected a sequence of floats")))?;
        put(&mut v.iter().copied(), v.len())?
    };
    Ok((buf, len))
}

fn homogeneous(iso: &Isometry3<f64>) -> [[f64; 4]; 4] {
    let h = iso.to_homogeneous();
    let mut out = [[0.0; 4]; 4];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = h[(r, c)];
        }
    }
    out
}

fn inertia_tuple<'py>(py: Python<'py>, b: &Inertia) -> InertiaTuple<'py> {
    let rows: Vec<Vec<f64>> = (0..3).map(|r| (0..3).map(|c| b.inertia[(r, c)]).collect()).collect();
    (b.mass, PyArray1::from_slice(py, b.com.as_slice()), PyArray2::from_vec2(py, &rows).expect("3×3"))
}

#[pymethods]
impl Arm {
    /// Joint efforts τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q) (N·m, N; rigid-body terms, payload and
    /// gravity) for positions `q` (rad, m), velocities `qd` (rad/s, m/s) and accelerations
    /// `qdd` (rad/s², m/s²). Returns a float array of `dof` entries.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ((q, nq), (qd, nqd), (qdd, nqdd)) = (vector(q, "q")?, vector(qd, "qd")?, vector(qdd, "qdd")?);
        let n = self.model.dof();
        let mut tau = [0.0; MAX];
        dynamics::inverse_dynamics(&self.model, &q[..nq], &qd[..nqd], &qdd[..nqdd], &mut tau[..n]).map_err(err)?;
        Ok(PyArray1::from_slice(py, &tau[..n]))
    }

    /// The joint-space mass matrix M(q) (kg·m², kg·m, kg) at positions `q` (rad, m), as a
    /// `dof × dof` symmetric float array. Rigid-body terms and payload; no rotor inertia.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, nq) = vector(q, "q")?;
        let n = self.model.dof();
        let mut m = [0.0; MAX * MAX];
        dynamics::mass_matrix(&self.model, &q[..nq], &mut m[..n * n]).map_err(err)?;
        PyArray1::from_slice(py, &m[..n * n]).reshape([n, n])
    }

    /// Gravity efforts g(q) (N·m, N) at positions `q` (rad, m).
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, nq) = vector(q, "q")?;
        let n = self.model.dof();
        let mut tau = [0.0; MAX];
        dynamics::gravity(&self.model, &q[..nq], &mut tau[..n]).map_err(err)?;
        Ok(PyArray1::from_slice(py, &tau[..n]))
    }

    /// Coriolis and centrifugal efforts C(q, q̇)·q̇ (N·m, N), without gravity, at positions `q`
    /// (rad, m) and velocities `qd` (rad/s, m/s).
    fn coriolis<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ((q, nq), (qd, nqd)) = (vector(q, "q")?, vector(qd, "qd")?);
        let n = self.model.dof();
        let mut tau = [0.0; MAX];
        dynamics::coriolis(&self.model, &q[..nq], &qd[..nqd], &mut tau[..n]).map_err(err)?;
        Ok(PyArray1::from_slice(py, &tau[..n]))
    }

    /// Joint accelerations q̈ (rad/s², m/s²) of the rigid arm (no rotor inertia) under efforts
    /// `tau` (N·m, N) at positions `q` (rad, m) and velocities `qd` (rad/s, m/s). With
    /// `armature` (kg·m², kg per joint) the rotors' inertia is added to the mass matrix's
    /// diagonal; `armature=True` uses the model's own drives.
    #[pyo3(signature = (q, qd, tau, armature=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        armature: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ((q, nq), (qd, nqd), (tau, nt)) = (vector(q, "q")?, vector(qd, "qd")?, vector(tau, "tau")?);
        let n = self.model.dof();
        let mut qdd = [0.0; MAX];
        match armature {
            None => dynamics::forward_dynamics(&self.model, &q[..nq], &qd[..nqd], &tau[..nt], &mut qdd[..n]),
            Some(a) => {
                let (arm, na) = if let Ok(true) = a.extract::<bool>() {
                    let mut buf = [0.0; MAX];
                    self.model.armature(&mut buf[..n]).map_err(err)?;
                    (buf, n)
                } else {
                    vector(a, "armature")?
                };
                dynamics::forward_dynamics_with_armature(&self.model, &q[..nq], &qd[..nqd], &tau[..nt], &arm[..na], &mut qdd[..n])
            }
        }
        .map_err(err)?;
        Ok(PyArray1::from_slice(py, &qdd[..n]))
    }

    /// Each drive's rotor inertia seen at its joint, Jm·G² (kg·m², kg), as a float array.
    fn armature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.model.dof();
        let mut a = [0.0; MAX];
        self.model.armature(&mut a[..n]).map_err(err)?;
        Ok(PyArray1::from_slice(py, &a[..n]))
    }

    /// Each joint's placement: the `dof × 4 × 4` homogeneous transforms (m) from the previous
    /// joint's moving frame (the base, for the first) to the joint's frame at zero position.
    fn joint_placements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let v: Vec<Vec<Vec<f64>>> =
            self.model.joints().iter().map(|j| homogeneous(&j.placement).iter().map(|r| r.to_vec()).collect()).collect();
        PyArray3::from_vec3(py, &v).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Each joint's unit axis in its own frame, a `dof × 3` float array.
    fn joint_axes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<Vec<f64>> = self.model.joints().iter().map(|j| j.axis.as_slice().to_vec()).collect();
        PyArray2::from_vec2(py, &v).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Each joint's kind, `"revolute"` or `"prismatic"`.
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.model
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// Each link's mass properties in its joint's moving frame: a list of
    /// `(mass kg, centre of mass (3,) m, inertia about the centre of mass (3, 3) kg·m²)`.
    fn link_inertias<'py>(&self, py: Python<'py>) -> Vec<InertiaTuple<'py>> {
        self.model.joints().iter().map(|j| inertia_tuple(py, &j.link)).collect()
    }

    /// The payload held at the flange, `(mass, com, inertia)` as for `link_inertias`, in the
    /// flange frame.
    fn payload<'py>(&self, py: Python<'py>) -> InertiaTuple<'py> {
        inertia_tuple(py, self.model.payload())
    }

    /// The fixed transform (4 × 4, m) from the last joint's moving frame to the flange.
    fn flange_placement<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<Vec<f64>> = homogeneous(self.model.flange()).iter().map(|r| r.to_vec()).collect();
        PyArray2::from_vec2(py, &v).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The model's gravity acceleration in the base frame (m/s²), a 3-vector.
    fn gravity_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.gravity().as_slice())
    }
}
