//! The typed results: the classes of `armctl._results` (Python), which the bindings fill from
//! the dicts they build (`Event`, `Evaluation`, `PlantState`, `PlantDescription`, `Move`,
//! `JointGains`, `ControlState`).

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;

static MODULE: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

fn module(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    MODULE
        .get_or_try_init(py, || py.import("armctl._results").map(Bound::unbind))
        .map(|m| m.bind(py))
}

/// The record `class` (an `armctl._results._Record`) of the dict `d`, which it keeps.
pub(crate) fn record<'py>(
    py: Python<'py>,
    class: &str,
    d: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    module(py)?.getattr(class)?.call_method1("_from_dict", (d,))
}

/// The `ControlState` member named `name`.
pub(crate) fn control_state<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    module(py)?.getattr("ControlState")?.call1((name,))
}

/// A `Move` handle: its id, the plan (a `Trajectory` or `JerkTrajectory`), its target (rad).
pub(crate) fn new_move<'py>(
    py: Python<'py>,
    id: u32,
    trajectory: Py<PyAny>,
    target: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    module(py)?
        .getattr("Move")?
        .call_method1("_create", (id, trajectory, target))
}

/// `JointGains(kp N·m/rad, ki N·m/(rad·s), kd N·m·s/rad)`.
pub(crate) fn joint_gains<'py>(
    py: Python<'py>,
    g: &armctl::control::JointGains,
) -> PyResult<Bound<'py, PyAny>> {
    module(py)?
        .getattr("JointGains")?
        .call1((g.proportional, g.integral, g.derivative))
}
