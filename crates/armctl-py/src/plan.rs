#![allow(clippy::type_complexity)]
//! Python bindings of `armctl::plan`: `plan(...)`, a reusable `Planner`, the `Trajectory` it
//! returns and the `PlanError` exception. Every call goes through the core's run-time
//! joint-count entry (`plan_dyn_into`), up to `armctl::MAX_DOF` joints.

use armctl::plan::{self as core_plan, DynProblem, DynTrajectory, PlanOptions, Shape, Synchronization};
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

pyo3::create_exception!(
    armctl,
    PlanError,
    PyValueError,
    "A refused plan: `.joint` names the joint (from 0), `.kind` the class (\"invalid_input\", \
     \"out_of_reach\", \"illogical\", \"infeasible_duration\")."
);

const MAX_N: usize = MAX_DOF;

fn plan_error(py: Python<'_>, e: core_plan::PlanError) -> PyErr {
    let err = PlanError::new_err(e.to_string());
    let v = err.value(py);
    let _ = v.setattr("joint", e.joint());
    let _ = v.setattr("kind", e.kind().as_str());
    err
}

/// More joints than the core plans: the core's own error, so the message and `.kind` match.
fn too_many(py: Python<'_>, got: usize) -> PyErr {
    plan_error(py, core_plan::PlanError::TooManyJoints { joint: MAX_N, got, max: MAX_N })
}

fn invalid(py: Python<'_>, joint: usize, msg: String) -> PyErr {
    let err = PlanError::new_err(msg);
    let v = err.value(py);
    let _ = v.setattr("joint", joint);
    let _ = v.setattr("kind", "invalid_input");
    err
}

/// Reads a sequence of floats (list, tuple or 1-D array) into a stack buffer; returns its length.
fn read_vec(obj: &Bound<'_, PyAny>, out: &mut [f64; MAX_N], name: &str) -> PyResult<usize> {
    if let Ok(list) = obj.cast::<PyList>() {
        let n = list.len();
        if n > MAX_N {
            return Err(too_many(obj.py(), n));
        }
        let ptr = list.as_ptr();
        for (i, slot) in out.iter_mut().enumerate().take(n) {
            // SAFETY: `i < len(list)` and the list is alive for the whole loop (borrowed item,
            // not kept); PyFloat_AsDouble accepts any object and reports failure via -1 and an
            // exception, checked below.
            let v =
                unsafe { pyo3::ffi::PyFloat_AsDouble(pyo3::ffi::PyList_GET_ITEM(ptr, i as isize)) };
            if v == -1.0 {
                if let Some(e) = PyErr::take(obj.py()) {
                    return Err(PyTypeError::new_err(format!("{name}[{i}]: {e}")));
                }
            }
            *slot = v;
        }
        return Ok(n);
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        let n = t.len();
        if n > MAX_N {
            return Err(too_many(obj.py(), n));
        }
        for (i, item) in t.iter().enumerate() {
            out[i] = item.extract::<f64>()?;
        }
        return Ok(n);
    }
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        let ro = a.readonly();
        let s = ro
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        if s.len() > MAX_N {
            return Err(too_many(obj.py(), s.len()));
        }
        out[..s.len()].copy_from_slice(s);
        return Ok(s.len());
    }
    let v: Vec<f64> = obj
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a sequence of floats")))?;
    if v.len() > MAX_N {
        return Err(too_many(obj.py(), v.len()));
    }
    out[..v.len()].copy_from_slice(&v);
    Ok(v.len())
}

fn parse_sync(s: &str) -> PyResult<Synchronization> {
    match s {
        "paper" => Ok(Synchronization::Paper),
        "exact" => Ok(Synchronization::Exact),
        _ => Err(PyValueError::new_err(format!(
            "sync must be \"paper\" or \"exact\", not {s:?}"
        ))),
    }
}

fn parse_shape(s: &str) -> PyResult<Shape> {
    match s {
        "spread" => Ok(Shape::Spread),
        "trapezoid" => Ok(Shape::Trapezoid),
        _ => Err(PyValueError::new_err(format!(
            "shape must be \"spread\" or \"trapezoid\", not {s:?}"
        ))),
    }
}

#[allow(clippy::too_many_arguments)]
fn gather(
    py: Python<'_>,
    position: &Bound<'_, PyAny>,
    velocity: &Bound<'_, PyAny>,
    target_position: &Bound<'_, PyAny>,
    target_velocity: &Bound<'_, PyAny>,
    max_velocity: &Bound<'_, PyAny>,
    max_acceleration: &Bound<'_, PyAny>,
    position_limits: Option<&Bound<'_, PyAny>>,
) -> PyResult<DynProblem> {
    let mut inp = DynProblem::new(0);
    let names = [
        "position",
        "velocity",
        "target_position",
        "target_velocity",
        "max_velocity",
        "max_acceleration",
    ];
    let objs = [
        position,
        velocity,
        target_position,
        target_velocity,
        max_velocity,
        max_acceleration,
    ];
    for (k, (o, name)) in objs.iter().zip(names).enumerate() {
        let slot = match k {
            0 => &mut inp.position,
            1 => &mut inp.velocity,
            2 => &mut inp.target_position,
            3 => &mut inp.target_velocity,
            4 => &mut inp.max_velocity,
            _ => &mut inp.max_acceleration,
        };
        let n = read_vec(o, slot, name)?;
        if k == 0 {
            inp.dof = n;
        } else if n != inp.dof {
            return Err(invalid(
                py,
                n.min(inp.dof),
                format!("{name} has {n} joints, position has {}", inp.dof),
            ));
        }
    }
    if inp.dof == 0 {
        return Err(plan_error(py, core_plan::PlanError::NoJoints { joint: 0 }));
    }
    match position_limits {
        None => {}
        Some(lim) => {
            let seq: Vec<(f64, f64)> = lim.extract().map_err(|_| {
                PyTypeError::new_err("position_limits: expected a sequence of (min, max) pairs")
            })?;
            if seq.len() != inp.dof {
                return Err(invalid(
                    py,
                    seq.len().min(inp.dof),
                    format!(
                        "position_limits has {} joints, position has {}",
                        seq.len(),
                        inp.dof
                    ),
                ));
            }
            for (i, (lo, hi)) in seq.into_iter().enumerate() {
                inp.min_position[i] = lo;
                inp.max_position[i] = hi;
            }
        }
    }
    Ok(inp)
}

/// A synchronised plan. SI units: rad (or m), rad/s, rad/s², s.
#[pyclass(module = "armctl", name = "Trajectory", frozen)]
pub struct PyTrajectory {
    inner: Box<DynTrajectory>,
}

fn list_f64<'py>(py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, v)
}

/// Plans into a trajectory on the heap (no copy of the result).
fn run_plan(inp: &DynProblem, o: &PlanOptions) -> Result<PyTrajectory, core_plan::PlanError> {
    let mut t = Box::<DynTrajectory>::default();
    core_plan::plan_dyn_into(inp, o, &mut t)?;
    Ok(PyTrajectory { inner: t })
}

#[pymethods]
impl PyTrajectory {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// Common duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// Each joint's own minimum time (s), as a list.
    #[getter]
    fn min_durations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        list_f64(py, self.inner.min_durations())
    }
    /// Each joint's blocked interval (s, s) or None.
    #[getter]
    fn blocked_intervals(&self) -> Vec<Option<(f64, f64)>> {
        self.inner.blocked_intervals().to_vec()
    }
    /// Final positions (rad), numpy array.
    #[getter]
    fn final_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut b = [0.0; MAX_N];
        for (o, p) in b.iter_mut().zip(self.inner.profiles()) {
            *o = p.final_position();
        }
        PyArray1::from_slice(py, &b[..self.inner.dof()])
    }
    /// Final velocities each joint really ends with (rad/s), numpy array.
    #[getter]
    fn final_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut b = [0.0; MAX_N];
        for (o, p) in b.iter_mut().zip(self.inner.profiles()) {
            *o = p.final_velocity();
        }
        PyArray1::from_slice(py, &b[..self.inner.dof()])
    }
    /// Which joints gave up final velocity (list of bool).
    #[getter]
    fn relaxed(&self) -> Vec<bool> {
        self.inner.relaxed().to_vec()
    }
    /// Whether any joint moves faster than `daring_fraction` of its velocity limit.
    #[getter]
    fn daring(&self) -> bool {
        self.inner.daring()
    }
    /// Per joint: moves faster than `daring_fraction` of its velocity limit (list of bool).
    #[getter]
    fn daring_joints(&self) -> Vec<bool> {
        self.inner.daring_joints().to_vec()
    }
    /// Per joint: faster than both its start and final velocities where `forbid_overspeed`
    /// could not keep that band (list of bool; all false with the option off).
    #[getter]
    fn overspeed_joints(&self) -> Vec<bool> {
        self.inner.overspeed_joints().to_vec()
    }
    /// Whether the paper policy had to lengthen the time-to-go.
    #[getter]
    fn extended(&self) -> bool {
        self.inner.extended()
    }
    /// (min, max) position of each joint during the motion (rad).
    #[getter]
    fn position_extrema(&self) -> Vec<(f64, f64)> {
        self.inner.profiles().iter().map(|p| p.position_extrema()).collect()
    }
    /// State at time `t` (s): (position, velocity, acceleration) numpy arrays of length N. A NaN
    /// time raises `PlanError` (kind "invalid_input").
    fn at_time<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let mut s = [core_plan::JointState::default(); MAX_N];
        self.inner.try_at_into(t, &mut s).map_err(|e| plan_error(py, e))?;
        let n = self.inner.dof();
        let mut b = [[0.0; MAX_N]; 3];
        for (i, j) in s[..n].iter().enumerate() {
            b[0][i] = j.position;
            b[1][i] = j.velocity;
            b[2][i] = j.acceleration;
        }
        Ok((
            PyArray1::from_slice(py, &b[0][..n]),
            PyArray1::from_slice(py, &b[1][..n]),
            PyArray1::from_slice(py, &b[2][..n]),
        ))
    }
    /// States at the times `ts` (s): (P, V, A) numpy arrays of shape (len(ts), N). A NaN time
    /// raises `PlanError`.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        ts: Vec<f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let n = self.dof();
        let m = ts.len();
        let (mut p, mut v, mut a) = (vec![0.0; m * n], vec![0.0; m * n], vec![0.0; m * n]);
        let mut s = [core_plan::JointState::default(); MAX_N];
        for (k, &t) in ts.iter().enumerate() {
            self.inner.try_at_into(t, &mut s).map_err(|e| plan_error(py, e))?;
            for (i, j) in s[..n].iter().enumerate() {
                p[k * n + i] = j.position;
                v[k * n + i] = j.velocity;
                a[k * n + i] = j.acceleration;
            }
        }
        Ok((
            PyArray1::from_vec(py, p).reshape([m, n])?,
            PyArray1::from_vec(py, v).reshape([m, n])?,
            PyArray1::from_vec(py, a).reshape([m, n])?,
        ))
    }
    /// One joint's constant-acceleration segments: list of (start_time s, position, velocity,
    /// acceleration).
    fn segments(&self, joint: usize) -> PyResult<Vec<(f64, f64, f64, f64)>> {
        let Some(p) = self.inner.profile(joint) else {
            return Err(PyValueError::new_err(format!("joint {joint} out of range")));
        };
        Ok(p.segments()
            .iter()
            .map(|s| (s.start_time, s.position, s.velocity, s.acceleration))
            .collect())
    }
    fn __repr__(&self) -> String {
        format!(
            "Trajectory(dof={}, duration={})",
            self.dof(),
            self.duration()
        )
    }
}

/// A reusable planner: options parsed once, then `plan(...)` per call (the lean path).
#[pyclass(module = "armctl", name = "Planner", frozen)]
pub struct PyPlanner {
    options: PlanOptions,
}

#[pymethods]
impl PyPlanner {
    #[new]
    #[pyo3(signature = (sync="paper", shape="spread", daring_fraction=0.8, reject_illogical=true, forbid_overspeed=false))]
    fn new(
        sync: &str,
        shape: &str,
        daring_fraction: f64,
        reject_illogical: bool,
        forbid_overspeed: bool,
    ) -> PyResult<Self> {
        Ok(Self {
            options: PlanOptions {
                synchronization: parse_sync(sync)?,
                shape: parse_shape(shape)?,
                daring_fraction,
                reject_illogical,
                forbid_overspeed,
            },
        })
    }

    /// Plans one motion (see `armctl.plan`).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (position, velocity, target_position, target_velocity, max_velocity, max_acceleration, position_limits=None))]
    fn plan(
        &self,
        py: Python<'_>,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        target_position: &Bound<'_, PyAny>,
        target_velocity: &Bound<'_, PyAny>,
        max_velocity: &Bound<'_, PyAny>,
        max_acceleration: &Bound<'_, PyAny>,
        position_limits: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let inp = gather(
            py,
            position,
            velocity,
            target_position,
            target_velocity,
            max_velocity,
            max_acceleration,
            position_limits,
        )?;
        run_plan(&inp, &self.options).map_err(|e| plan_error(py, e))
    }
}

/// Plans a synchronised, acceleration-limited motion of N ≤ 12 joints (rad, rad/s, rad/s²).
///
/// `position_limits`: None (unbounded) or a sequence of (min, max) per joint.
/// `sync`: "paper" (time-to-go = slowest joint; others may give up final velocity) or "exact"
/// (final states exactly; Ruckig's `Time` synchronisation). `shape`: "spread" or "trapezoid".
/// `forbid_overspeed`: the paper's "do not permit overspeeding" (see `overspeed_joints`).
/// Raises `PlanError` (a `ValueError`) with `.joint` (None for an option out of range) and
/// `.kind`; more than 12 joints is refused the same way.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (position, velocity, target_position, target_velocity, max_velocity, max_acceleration, position_limits=None, sync="paper", shape="spread", daring_fraction=0.8, reject_illogical=true, forbid_overspeed=false))]
fn plan(
    py: Python<'_>,
    position: &Bound<'_, PyAny>,
    velocity: &Bound<'_, PyAny>,
    target_position: &Bound<'_, PyAny>,
    target_velocity: &Bound<'_, PyAny>,
    max_velocity: &Bound<'_, PyAny>,
    max_acceleration: &Bound<'_, PyAny>,
    position_limits: Option<&Bound<'_, PyAny>>,
    sync: &str,
    shape: &str,
    daring_fraction: f64,
    reject_illogical: bool,
    forbid_overspeed: bool,
) -> PyResult<PyTrajectory> {
    let options = PlanOptions {
        synchronization: parse_sync(sync)?,
        shape: parse_shape(shape)?,
        daring_fraction,
        reject_illogical,
        forbid_overspeed,
    };
    let inp = gather(
        py,
        position,
        velocity,
        target_position,
        target_velocity,
        max_velocity,
        max_acceleration,
        position_limits,
    )?;
    run_plan(&inp, &options).map_err(|e| plan_error(py, e))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyPlanner>()?;
    m.add("PlanError", m.py().get_type::<PlanError>())?;
    Ok(())
}
