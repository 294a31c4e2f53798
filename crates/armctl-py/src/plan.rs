#![allow(clippy::type_complexity)]
//! Python bindings of `armctl::plan`: `plan(...)`, a reusable `Planner`, the `Trajectory` it
//! returns and the `PlanError` exception. The const-generic core is dispatched on N = 1..=16.

use armctl::plan::{self as core_plan, PlanOptions, Problem, Shape, Synchronization, Trajectory};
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

const MAX_N: usize = 16;

fn plan_error(py: Python<'_>, e: core_plan::PlanError) -> PyErr {
    let err = PlanError::new_err(e.to_string());
    let v = err.value(py);
    let _ = v.setattr("joint", e.joint());
    let _ = v.setattr("kind", e.kind().as_str());
    err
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
            return Err(PyValueError::new_err(format!(
                "{name}: at most {MAX_N} joints, got {n}"
            )));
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
            return Err(PyValueError::new_err(format!(
                "{name}: at most {MAX_N} joints, got {n}"
            )));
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
            return Err(PyValueError::new_err(format!(
                "{name}: at most {MAX_N} joints"
            )));
        }
        out[..s.len()].copy_from_slice(s);
        return Ok(s.len());
    }
    let v: Vec<f64> = obj
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a sequence of floats")))?;
    if v.len() > MAX_N {
        return Err(PyValueError::new_err(format!(
            "{name}: at most {MAX_N} joints"
        )));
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

/// The raw inputs of one call, in stack buffers.
struct Inputs {
    n: usize,
    v: [[f64; MAX_N]; 8],
}

macro_rules! dispatch {
    ($($n:literal => $var:ident),* $(,)?) => {
        enum AnyTrajectory { $($var(Box<Trajectory<$n>>)),* }

        fn run_plan(inp: &Inputs, o: &PlanOptions) -> Result<AnyTrajectory, core_plan::PlanError> {
            match inp.n {
                $($n => {
                    let a = |k: usize| -> [f64; $n] { core::array::from_fn(|i| inp.v[k][i]) };
                    let pr = Problem::<$n> {
                        position: a(0), velocity: a(1), target_position: a(2),
                        target_velocity: a(3), max_velocity: a(4), max_acceleration: a(5),
                        min_position: a(6), max_position: a(7),
                    };
                    let mut t = Box::<Trajectory<$n>>::default();
                    core_plan::plan_into(&pr, o, &mut t).map(|()| AnyTrajectory::$var(t))
                })*
                _ => Err(core_plan::PlanError::NoJoints { joint: 0 }),
            }
        }

        macro_rules! with_traj {
            ($e:expr, $t:ident => $body:expr) => {
                match $e { $(AnyTrajectory::$var($t) => $body),* }
            };
        }
    };
}

dispatch!(
    1 => T1, 2 => T2, 3 => T3, 4 => T4, 5 => T5, 6 => T6, 7 => T7, 8 => T8,
    9 => T9, 10 => T10, 11 => T11, 12 => T12, 13 => T13, 14 => T14, 15 => T15, 16 => T16,
);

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
) -> PyResult<Inputs> {
    let mut inp = Inputs {
        n: 0,
        v: [[0.0; MAX_N]; 8],
    };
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
        let n = read_vec(o, &mut inp.v[k], name)?;
        if k == 0 {
            inp.n = n;
        } else if n != inp.n {
            return Err(invalid(
                py,
                n.min(inp.n),
                format!("{name} has {n} joints, position has {}", inp.n),
            ));
        }
    }
    if inp.n == 0 {
        return Err(plan_error(py, core_plan::PlanError::NoJoints { joint: 0 }));
    }
    match position_limits {
        None => {
            inp.v[6] = [f64::NEG_INFINITY; MAX_N];
            inp.v[7] = [f64::INFINITY; MAX_N];
        }
        Some(lim) => {
            let seq: Vec<(f64, f64)> = lim.extract().map_err(|_| {
                PyTypeError::new_err("position_limits: expected a sequence of (min, max) pairs")
            })?;
            if seq.len() != inp.n {
                return Err(invalid(
                    py,
                    0,
                    format!(
                        "position_limits has {} joints, position has {}",
                        seq.len(),
                        inp.n
                    ),
                ));
            }
            for (i, (lo, hi)) in seq.into_iter().enumerate() {
                inp.v[6][i] = lo;
                inp.v[7][i] = hi;
            }
        }
    }
    Ok(inp)
}

/// A synchronised plan. SI units: rad (or m), rad/s, rad/s², s.
#[pyclass(module = "armctl", name = "Trajectory", frozen)]
pub struct PyTrajectory {
    inner: AnyTrajectory,
}

fn list_f64<'py>(py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, v)
}

#[pymethods]
impl PyTrajectory {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        with_traj!(&self.inner, t => t.min_durations().len())
    }
    /// Common duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        with_traj!(&self.inner, t => t.duration())
    }
    /// Each joint's own minimum time (s), as a list.
    #[getter]
    fn min_durations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        with_traj!(&self.inner, t => list_f64(py, &t.min_durations()))
    }
    /// Each joint's blocked interval (s, s) or None.
    #[getter]
    fn blocked_intervals(&self) -> Vec<Option<(f64, f64)>> {
        with_traj!(&self.inner, t => t.blocked_intervals().to_vec())
    }
    /// Final positions (rad), numpy array.
    #[getter]
    fn final_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_traj!(&self.inner, t => PyArray1::from_slice(py, &t.final_position()))
    }
    /// Final velocities each joint really ends with (rad/s), numpy array.
    #[getter]
    fn final_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_traj!(&self.inner, t => PyArray1::from_slice(py, &t.final_velocity()))
    }
    /// Which joints gave up final velocity (list of bool).
    #[getter]
    fn relaxed(&self) -> Vec<bool> {
        with_traj!(&self.inner, t => t.relaxed().to_vec())
    }
    /// Whether any joint moves faster than `daring_fraction` of its velocity limit.
    #[getter]
    fn daring(&self) -> bool {
        with_traj!(&self.inner, t => t.daring())
    }
    /// Per joint: moves faster than `daring_fraction` of its velocity limit (list of bool).
    #[getter]
    fn daring_joints(&self) -> Vec<bool> {
        with_traj!(&self.inner, t => t.daring_joints().to_vec())
    }
    /// Whether the paper policy had to lengthen the time-to-go.
    #[getter]
    fn extended(&self) -> bool {
        with_traj!(&self.inner, t => t.extended())
    }
    /// (min, max) position of each joint during the motion (rad).
    #[getter]
    fn position_extrema(&self) -> Vec<(f64, f64)> {
        with_traj!(&self.inner, t => t.position_extrema().to_vec())
    }
    /// State at time `t` (s): (position, velocity, acceleration) numpy arrays of length N.
    fn at_time<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> (
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    ) {
        let mut b = [[0.0; MAX_N]; 3];
        let n = with_traj!(&self.inner, tr => {
            let s = tr.at(t);
            for (i, j) in s.iter().enumerate() {
                b[0][i] = j.position;
                b[1][i] = j.velocity;
                b[2][i] = j.acceleration;
            }
            s.len()
        });
        (
            PyArray1::from_slice(py, &b[0][..n]),
            PyArray1::from_slice(py, &b[1][..n]),
            PyArray1::from_slice(py, &b[2][..n]),
        )
    }
    /// States at the times `ts` (s): (P, V, A) numpy arrays of shape (len(ts), N).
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
        with_traj!(&self.inner, tr => {
            for (k, &t) in ts.iter().enumerate() {
                for (i, j) in tr.at(t).iter().enumerate() {
                    p[k * n + i] = j.position;
                    v[k * n + i] = j.velocity;
                    a[k * n + i] = j.acceleration;
                }
            }
        });
        Ok((
            PyArray1::from_vec(py, p).reshape([m, n])?,
            PyArray1::from_vec(py, v).reshape([m, n])?,
            PyArray1::from_vec(py, a).reshape([m, n])?,
        ))
    }
    /// One joint's constant-acceleration segments: list of (start_time s, position, velocity,
    /// acceleration).
    fn segments(&self, joint: usize) -> PyResult<Vec<(f64, f64, f64, f64)>> {
        if joint >= self.dof() {
            return Err(PyValueError::new_err(format!("joint {joint} out of range")));
        }
        Ok(with_traj!(&self.inner, t => t
            .profile(joint)
            .segments()
            .iter()
            .map(|s| (s.start_time, s.position, s.velocity, s.acceleration))
            .collect()))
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
    #[pyo3(signature = (sync="paper", shape="spread", daring_fraction=0.8, reject_illogical=true))]
    fn new(
        sync: &str,
        shape: &str,
        daring_fraction: f64,
        reject_illogical: bool,
    ) -> PyResult<Self> {
        Ok(Self {
            options: PlanOptions {
                synchronization: parse_sync(sync)?,
                shape: parse_shape(shape)?,
                daring_fraction,
                reject_illogical,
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
        let inner = run_plan(&inp, &self.options).map_err(|e| plan_error(py, e))?;
        Ok(PyTrajectory { inner })
    }
}

/// Plans a synchronised, acceleration-limited motion of N ≤ 16 joints (rad, rad/s, rad/s²).
///
/// `position_limits`: None (unbounded) or a sequence of (min, max) per joint.
/// `sync`: "paper" (time-to-go = slowest joint; others may give up final velocity) or "exact"
/// (final states exactly; Ruckig's `Time` synchronisation). `shape`: "spread" or "trapezoid".
/// Raises `PlanError` (a `ValueError`) with `.joint` and `.kind`.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (position, velocity, target_position, target_velocity, max_velocity, max_acceleration, position_limits=None, sync="paper", shape="spread", daring_fraction=0.8, reject_illogical=true))]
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
) -> PyResult<PyTrajectory> {
    let options = PlanOptions {
        synchronization: parse_sync(sync)?,
        shape: parse_shape(shape)?,
        daring_fraction,
        reject_illogical,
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
    let inner = run_plan(&inp, &options).map_err(|e| plan_error(py, e))?;
    Ok(PyTrajectory { inner })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyPlanner>()?;
    m.add("PlanError", m.py().get_type::<PlanError>())?;
    Ok(())
}
