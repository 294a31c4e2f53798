//! Python bindings of `armctl::arm` rigid-body dynamics, as methods of `Arm`, and the model's
//! description as arrays (so other libraries can rebuild the same arm and compare).

use crate::arm::Arm;
use crate::convert::{self, Expect, Vector};
use crate::errors::{self, guard, Domain};
use armctl::arm::dynamics;
use armctl::arm::{Inertia, JointKind};
use armctl::nalgebra::Isometry3;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;

const MAX: usize = armctl::MAX_DOF;

/// Mass properties as Python sees them: `(mass, com (3,), inertia about the com (3, 3))`.
type InertiaTuple<'py> = (f64, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

impl Arm {
    /// A joint vector of this arm (one entry per joint), for the dynamics.
    fn joints_vec(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector> {
        convert::vector(obj, what, Expect::Arm(self.model.dof()), Domain::Dynamics)
    }
}

fn homogeneous(iso: &Isometry3<f64>) -> [[f64; 4]; 4] {
    convert::homogeneous(iso)
}

fn inertia_tuple<'py>(py: Python<'py>, b: &Inertia) -> InertiaTuple<'py> {
    let rows: Vec<Vec<f64>> = (0..3)
        .map(|r| (0..3).map(|c| b.inertia[(r, c)]).collect())
        .collect();
    (
        b.mass,
        PyArray1::from_slice(py, b.com.as_slice()),
        PyArray2::from_vec2(py, &rows).expect("3×3"),
    )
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
        let (q, qd, qdd) = (
            self.joints_vec(q, "q")?,
            self.joints_vec(qd, "qd")?,
            self.joints_vec(qdd, "qdd")?,
        );
        let n = self.model.dof();
        let mut tau = [0.0; MAX];
        guard(|| {
            dynamics::inverse_dynamics(&self.model, &q, &qd, &qdd, &mut tau[..n])
                .map_err(|e| errors::dynamics(py, e))
        })?;
        Ok(PyArray1::from_slice(py, &tau[..n]))
    }

    /// The joint-space mass matrix M(q) (kg·m², kg·m, kg) at positions `q` (rad, m), as a
    /// `dof × dof` symmetric float array. Rigid-body terms and payload; no rotor inertia.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joints_vec(q, "q")?;
        let n = self.model.dof();
        let mut m = [0.0; MAX * MAX];
        guard(|| {
            dynamics::mass_matrix(&self.model, &q, &mut m[..n * n])
                .map_err(|e| errors::dynamics(py, e))
        })?;
        PyArray1::from_slice(py, &m[..n * n]).reshape([n, n])
    }

    /// Gravity efforts g(q) (N·m, N) at positions `q` (rad, m).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.joints_vec(q, "q")?;
        let n = self.model.dof();
        let mut tau = [0.0; MAX];
        guard(|| {
            dynamics::gravity(&self.model, &q, &mut tau[..n]).map_err(|e| errors::dynamics(py, e))
        })?;
        Ok(PyArray1::from_slice(py, &tau[..n]))
    }

    /// Coriolis and centrifugal efforts C(q, q̇)·q̇ (N·m, N), without gravity, at positions `q`
    /// (rad, m) and velocities `qd` (rad/s, m/s).
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (self.joints_vec(q, "q")?, self.joints_vec(qd, "qd")?);
        let n = self.model.dof();
        let mut tau = [0.0; MAX];
        guard(|| {
            dynamics::coriolis(&self.model, &q, &qd, &mut tau[..n])
                .map_err(|e| errors::dynamics(py, e))
        })?;
        Ok(PyArray1::from_slice(py, &tau[..n]))
    }

    /// Joint accelerations q̈ (rad/s², m/s²) of the rigid arm (no rotor inertia) under efforts
    /// `tau` (N·m, N) at positions `q` (rad, m) and velocities `qd` (rad/s, m/s). With
    /// `armature` (kg·m², kg per joint) the rotors' inertia is added to the mass matrix's
    /// diagonal; `armature=True` uses the model's own drives (`False` or None: none). Raises
    /// `DynamicsError` naming the argument and joint.
    #[pyo3(signature = (q, qd, tau, armature=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        armature: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, tau) = (
            self.joints_vec(q, "q")?,
            self.joints_vec(qd, "qd")?,
            self.joints_vec(tau, "tau")?,
        );
        let n = self.model.dof();
        let mut qdd = [0.0; MAX];
        let arm = match armature {
            None => None,
            Some(a) if a.is_none() => None,
            Some(a) if a.extract::<bool>().is_ok() => {
                if a.extract::<bool>()? {
                    let mut buf = [0.0; MAX];
                    guard(|| {
                        self.model
                            .armature(&mut buf[..n])
                            .map_err(|e| errors::dynamics(py, e))
                    })?;
                    Some(buf)
                } else {
                    None
                }
            }
            Some(a) => Some(*self.joints_vec(a, "armature")?.as_array()),
        };
        guard(|| {
            match &arm {
                None => dynamics::forward_dynamics(&self.model, &q, &qd, &tau, &mut qdd[..n]),
                Some(a) => dynamics::forward_dynamics_with_armature(
                    &self.model,
                    &q,
                    &qd,
                    &tau,
                    &a[..n],
                    &mut qdd[..n],
                ),
            }
            .map_err(|e| errors::dynamics(py, e))
        })?;
        Ok(PyArray1::from_slice(py, &qdd[..n]))
    }

    /// Each drive's rotor inertia seen at its joint, Jm·G² (kg·m², kg), as a float array.
    fn armature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.model.dof();
        let mut a = [0.0; MAX];
        guard(|| {
            self.model
                .armature(&mut a[..n])
                .map_err(|e| errors::dynamics(py, e))
        })?;
        Ok(PyArray1::from_slice(py, &a[..n]))
    }

    /// Each joint's placement: the `dof × 4 × 4` homogeneous transforms (m) from the previous
    /// joint's moving frame (the base, for the first) to the joint's frame at zero position.
    fn joint_placements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let v: Vec<Vec<Vec<f64>>> = self
            .model
            .joints()
            .iter()
            .map(|j| {
                homogeneous(&j.placement)
                    .iter()
                    .map(|r| r.to_vec())
                    .collect()
            })
            .collect();
        PyArray3::from_vec3(py, &v).map_err(PyErr::from)
    }

    /// Each joint's unit axis in its own frame (dimensionless), a `dof × 3` float array.
    fn joint_axes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<Vec<f64>> = self
            .model
            .joints()
            .iter()
            .map(|j| j.axis.as_slice().to_vec())
            .collect();
        PyArray2::from_vec2(py, &v).map_err(PyErr::from)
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
        self.model
            .joints()
            .iter()
            .map(|j| inertia_tuple(py, &j.link))
            .collect()
    }

    /// The payload held at the flange, `(mass kg, centre of mass (3,) m, inertia about the
    /// centre of mass (3, 3) kg·m²)` in the flange frame.
    fn payload<'py>(&self, py: Python<'py>) -> InertiaTuple<'py> {
        inertia_tuple(py, self.model.payload())
    }

    /// The fixed transform (4 × 4, m) from the last joint's moving frame to the flange.
    fn flange_placement<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<Vec<f64>> = homogeneous(self.model.flange())
            .iter()
            .map(|r| r.to_vec())
            .collect();
        PyArray2::from_vec2(py, &v).map_err(PyErr::from)
    }

    /// The model's gravity acceleration in the base frame (m/s²), a 3-vector.
    fn gravity_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.gravity().as_slice())
    }
}
