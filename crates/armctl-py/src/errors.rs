//! The one exception tree of the Python package, and the conversion of every core error into it.
//!
//! ```text
//! ValueError
//!  └── armctl.Error            .joint (int or None), .setting (str or None)
//!       ├── PlanError          .kind: "invalid_input" | "out_of_reach" | "illogical" | "infeasible_duration"
//!       ├── ModelError
//!       ├── KinematicsError
//!       │    └── IkError
//!       ├── DynamicsError
//!       ├── SimError
//!       ├── ControlError
//!       ├── ScenarioError      .file, .line, .column, .key, .kind
//!       └── FileError          also an OSError: .errno, .strerror, .filename
//! ```
//!
//! `.joint` is the joint (from 0) the core's error names, `None` where it names none; `.setting`
//! is the keyword argument at fault where a configuration value is refused. A Rust panic never
//! reaches Python as `PanicException`: [`guard`] turns it into `armctl.Error`.

use armctl::arm::dynamics::DynamicsError as CoreDynamicsError;
use armctl::arm::{
    IkError as CoreIkError, KinematicsError as CoreKinematicsError, MjcfError as CoreMjcfError,
    ModelError as CoreModelError,
};
use armctl::control::{ControlError as CoreControlError, FaultReason};
use armctl::log::LogError;
use armctl::plan::PlanError as CorePlanError;
use armctl::sim::SimError as CoreSimError;
use armctl_cli::scenario::{ErrorKind as ScenarioErrorKind, ScenarioError as CoreScenarioError};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use std::path::Path;

create_exception!(
    armctl,
    Error,
    PyValueError,
    "The base of every error armctl raises (a ValueError). `.joint`: the joint (from 0) at fault, \
     or None; `.setting`: the keyword argument at fault where a configuration value was refused, \
     or None."
);
create_exception!(
    armctl,
    PlanError,
    Error,
    "A refused plan: `.joint` names the joint (from 0; None for an option out of range), `.kind` \
     the class (\"invalid_input\", \"out_of_reach\", \"illogical\", \"infeasible_duration\")."
);
create_exception!(
    armctl,
    ModelError,
    Error,
    "An arm model could not be built or changed (bad URDF, bad parameter, bad payload)."
);
create_exception!(
    armctl,
    KinematicsError,
    Error,
    "Forward or inverse kinematics refused its input (wrong length, non-finite position, a pose \
     that is not a rigid transform) or has no answer."
);
create_exception!(
    armctl,
    IkError,
    KinematicsError,
    "Inverse kinematics has no answer (out of reach, out of range, no convergence)."
);
create_exception!(
    armctl,
    DynamicsError,
    Error,
    "The rigid-body dynamics refused its input (wrong length, non-finite value) or has no answer \
     (a singular mass matrix)."
);
create_exception!(
    armctl,
    SimError,
    Error,
    "The simulated plant refused a call (wrong length, non-finite command, bad option, foreign \
     snapshot) or its step diverged (the state was kept)."
);
create_exception!(
    armctl,
    ControlError,
    Error,
    "The controller refused a call or a setting (wrong length, non-finite value, out-of-range \
     setting, no measurement yet, in fault, full queue, time not advancing); the controller is \
     left as it was. A move the planner refuses raises PlanError instead."
);

create_exception!(
    armctl,
    ScenarioError,
    Error,
    "A scenario file was refused (what `armctl run` refuses, with the same message): `.file` \
     the file, `.line` and `.column` (from 1; 0 where the mistake has no place in the file), \
     `.key` the key as a path (\"controller.supervisor.ease\", \"moves[1].target[2]\"; \"\" for \
     none), `.kind` the class (\"io\" for a file it names that cannot be read, \"syntax\", \
     \"unknown_key\", \"wrong_type\", \"missing_key\", \"invalid_value\", \"illegal_move\")."
);

const FILE_ERROR_DOC: &str =
    "A file armctl was to read or write could not be (a scenario file, a run log, its folder): \
     an OSError as well as an armctl.Error, with `.errno`, `.strerror` and `.filename` (the path) \
     where the system gave an error number; the message names the path.";

/// `armctl.FileError(OSError, armctl.Error)`: made at import (pyo3 makes exceptions of one
/// base only), kept here to raise.
static FILE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn file_error_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let t = FILE_ERROR.get_or_try_init(py, || -> PyResult<Py<PyType>> {
        let bases = PyTuple::new(py, [py.get_type::<PyOSError>(), py.get_type::<Error>()])?;
        let ns = PyDict::new(py);
        ns.set_item("__module__", "armctl")?;
        ns.set_item("__doc__", FILE_ERROR_DOC)?;
        Ok(py
            .get_type::<PyType>()
            .call1(("FileError", bases, ns))?
            .cast_into::<PyType>()?
            .unbind())
    })?;
    Ok(t.bind(py))
}

/// `FileError` for `path`: `(errno, strerror, path)` where the system gave an error number
/// (`[Errno 2] No such file or directory: 'path'`), else the message `path: what happened`.
pub fn file(py: Python<'_>, path: &Path, e: &std::io::Error) -> PyErr {
    let ty = match file_error_type(py) {
        Ok(t) => t.clone(),
        Err(err) => return err,
    };
    match e.raw_os_error() {
        Some(errno) => {
            // io::Error's text ends with " (os error N)": the errno is given apart
            let text = e.to_string();
            let strerror = text
                .strip_suffix(&format!(" (os error {errno})"))
                .unwrap_or(&text)
                .to_string();
            PyErr::from_type(ty, (errno, strerror, path.display().to_string()))
        }
        None => PyErr::from_type(ty, (format!("{}: {e}", path.display()),)),
    }
}

/// The error of a run log that could not be written: `FileError` for the system's refusals
/// (naming the file), `armctl.Error` for the rest (the writer thread, a header without joints).
pub fn log(py: Python<'_>, e: LogError) -> PyErr {
    match e {
        LogError::Io { path, source } => file(py, &path, &source),
        e @ LogError::Mcap { .. } => match file_error_type(py) {
            Ok(t) => PyErr::from_type(t.clone(), (e.to_string(),)),
            Err(err) => err,
        },
        e => with_attrs(py, Error::new_err(e.to_string()), None, None, None),
    }
}

/// `ScenarioError` with the file, place, key and kind the reader names; its message is the
/// one `armctl run` prints.
pub fn scenario(py: Python<'_>, e: CoreScenarioError) -> PyErr {
    let kind = match e.kind {
        ScenarioErrorKind::Io => "io",
        ScenarioErrorKind::Syntax => "syntax",
        ScenarioErrorKind::UnknownKey => "unknown_key",
        ScenarioErrorKind::WrongType => "wrong_type",
        ScenarioErrorKind::MissingKey => "missing_key",
        ScenarioErrorKind::InvalidValue => "invalid_value",
        ScenarioErrorKind::IllegalMove => "illegal_move",
    };
    let err = with_attrs(
        py,
        ScenarioError::new_err(e.to_string()),
        None,
        None,
        Some(kind),
    );
    let v = err.value(py);
    let _ = v.setattr("file", e.file.display().to_string());
    let _ = v.setattr("line", e.line);
    let _ = v.setattr("column", e.column);
    let _ = v.setattr("key", &e.key);
    err
}

/// Which class an error of the binding's own checks (argument lengths, shapes, types of value)
/// belongs to: the module whose call it was.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    Plan,
    Model,
    Kinematics,
    Dynamics,
    Sim,
    Control,
}

impl Domain {
    /// An error of this domain with `.joint` (and `.kind = "invalid_input"` for a plan).
    pub fn err(self, py: Python<'_>, joint: Option<usize>, msg: impl Into<String>) -> PyErr {
        let msg = msg.into();
        let e = match self {
            Domain::Plan => PlanError::new_err(msg),
            Domain::Model => ModelError::new_err(msg),
            Domain::Kinematics => KinematicsError::new_err(msg),
            Domain::Dynamics => DynamicsError::new_err(msg),
            Domain::Sim => SimError::new_err(msg),
            Domain::Control => ControlError::new_err(msg),
        };
        with_attrs(
            py,
            e,
            joint,
            None,
            (self == Domain::Plan).then_some("invalid_input"),
        )
    }

    /// An error of this domain about the keyword argument `setting` (`.setting` set).
    pub fn setting(
        self,
        py: Python<'_>,
        setting: &str,
        joint: Option<usize>,
        msg: impl Into<String>,
    ) -> PyErr {
        let e = self.err(py, joint, msg);
        let _ = e.value(py).setattr("setting", setting);
        e
    }
}

fn with_attrs(
    py: Python<'_>,
    e: PyErr,
    joint: Option<usize>,
    setting: Option<&str>,
    kind: Option<&str>,
) -> PyErr {
    let v = e.value(py);
    let _ = v.setattr("joint", joint);
    if let Some(s) = setting {
        let _ = v.setattr("setting", s);
    }
    if let Some(k) = kind {
        let _ = v.setattr("kind", k);
    }
    e
}

/// `PlanError` from the planner's refusal, with `.joint` and `.kind`.
pub fn plan(py: Python<'_>, e: CorePlanError) -> PyErr {
    let kind = e.kind().as_str();
    with_attrs(
        py,
        PlanError::new_err(e.to_string()),
        e.joint(),
        None,
        Some(kind),
    )
}

/// `ModelError` with the joint the core names.
pub fn model(py: Python<'_>, e: CoreModelError) -> PyErr {
    let joint = match &e {
        CoreModelError::InvalidParameter { joint, .. }
        | CoreModelError::NoSuchJoint { joint, .. } => Some(*joint),
        _ => None,
    };
    with_attrs(py, ModelError::new_err(e.to_string()), joint, None, None)
}

/// `ModelError` for an arm that could not be written as MJCF, with the joint it names, and
/// `.setting` for a refused payload (`"payload"`: not physical, or an inertia MuJoCo cannot hold)
/// or option (its keyword).
pub fn mjcf(py: Python<'_>, e: CoreMjcfError) -> PyErr {
    let setting = match &e {
        CoreMjcfError::Model(CoreModelError::InvalidArmParameter {
            part: "payload", ..
        })
        | CoreMjcfError::Unrepresentable { joint: None, .. } => Some("payload"),
        CoreMjcfError::InvalidOption { quantity, .. } => Some(*quantity),
        _ => None,
    };
    with_attrs(
        py,
        ModelError::new_err(e.to_string()),
        e.joint(),
        setting,
        None,
    )
}

/// `KinematicsError` with the joint the core names.
pub fn kinematics(py: Python<'_>, e: CoreKinematicsError) -> PyErr {
    let (joint, setting) = match &e {
        CoreKinematicsError::NotFinite { joint, .. } => (Some(*joint), None),
        CoreKinematicsError::Length { .. } => (None, None),
        CoreKinematicsError::UnknownFrame { .. } => (None, Some("frame")),
    };
    with_attrs(
        py,
        KinematicsError::new_err(e.to_string()),
        joint,
        setting,
        None,
    )
}

/// `IkError` (a `KinematicsError`) for a pose without an answer; a bad argument is a plain
/// `KinematicsError`.
pub fn ik(py: Python<'_>, e: CoreIkError) -> PyErr {
    match e {
        CoreIkError::Argument(a) => kinematics(py, a),
        CoreIkError::OutOfRange { joint, .. } => {
            with_attrs(py, IkError::new_err(e.to_string()), Some(joint), None, None)
        }
        other => with_attrs(py, IkError::new_err(other.to_string()), None, None, None),
    }
}

/// `DynamicsError` with the joint the core names (the row of a mass-matrix entry).
pub fn dynamics(py: Python<'_>, e: CoreDynamicsError) -> PyErr {
    let joint = match e {
        CoreDynamicsError::NotFinite { joint, .. } | CoreDynamicsError::Singular { joint } => {
            Some(joint)
        }
        CoreDynamicsError::NotFiniteEntry { row, .. } => Some(row),
        CoreDynamicsError::Length { .. } => None,
    };
    with_attrs(py, DynamicsError::new_err(e.to_string()), joint, None, None)
}

/// `SimError` with the joint the core names; the model, kinematics and dynamics errors it wraps
/// keep their own classes.
pub fn sim(py: Python<'_>, e: CoreSimError) -> PyErr {
    let (joint, setting) = match &e {
        CoreSimError::Model(m) => return model(py, m.clone()),
        CoreSimError::Kinematics(k) => return kinematics(py, k.clone()),
        CoreSimError::Dynamics(d) => return dynamics(py, *d),
        CoreSimError::NotFinite { joint, .. }
        | CoreSimError::NoSuchJoint { joint, .. }
        | CoreSimError::SingularInertia { joint }
        | CoreSimError::Diverged { joint, .. }
        | CoreSimError::DragTooStiff { joint, .. } => (Some(*joint), None),
        CoreSimError::InvalidConfig(armctl::InvalidSetting {
            joint, quantity, ..
        }) => (*joint, Some(*quantity)),
        CoreSimError::Length { expected, got, .. } => (Some((*expected).min(*got)), None),
        CoreSimError::ForeignSnapshot { .. } => (None, None),
    };
    with_attrs(py, SimError::new_err(e.to_string()), joint, setting, None)
}

/// The keyword argument of `armctl.Controller(...)` a core configuration quantity comes from,
/// and how the message names it.
pub fn control_setting(quantity: &str) -> (&str, &str) {
    match quantity {
        "supervisor.ease" => ("ease", "ease"),
        "supervisor.min_fraction" => ("min_fraction", "min_fraction"),
        "supervisor.replan_latency" => ("replan_latency", "replan_latency"),
        "supervisor.min_samples" => ("min_samples", "min_samples"),
        "supervisor.state_samples" => ("state_samples", "state_samples"),
        "servo.bumpless_time_constant" => ("bumpless_time_constant", "bumpless_time_constant"),
        "servo.integral_deadband" => ("integral_deadband", "integral_deadband"),
        "servo.integral_closing_horizon" => {
            ("integral_closing_horizon", "integral_closing_horizon")
        }
        "servo.coupled_rate_limit" => ("coupled_rate_limit", "coupled_rate_limit"),
        "servo.integral.horizon" => ("integral", "integral horizon"),
        "servo.smoothing" => ("smoothing", "smoothing memory length"),
        "plan.daring_fraction" => ("daring_fraction", "daring_fraction"),
        "servo.feedforward.payload" => ("payload_feedforward", "payload_feedforward"),
        "gains.proportional" => ("gains", "gains kp"),
        "gains.integral" => ("gains", "gains ki"),
        "gains.derivative" => ("gains", "gains kd"),
        q => (q, q),
    }
}

/// The error of a controller call: a planner refusal is a `PlanError`, a model, kinematics or
/// dynamics failure keeps its class, everything else is a `ControlError` (with `.setting` for a
/// refused configuration value, named as the keyword argument).
pub fn control(py: Python<'_>, e: CoreControlError) -> PyErr {
    match e {
        CoreControlError::Plan(p) => plan(py, p),
        CoreControlError::Ik(i) => ik(py, i),
        CoreControlError::Model(m) => model(py, m),
        CoreControlError::Dynamics(d) => dynamics(py, d),
        CoreControlError::InvalidConfig(armctl::InvalidSetting {
            joint,
            quantity,
            value,
            reason,
        }) => {
            let (setting, label) = control_setting(quantity);
            let at = joint.map(|j| format!("joint {j}: ")).unwrap_or_default();
            let msg = format!("{at}{label} = {value} is invalid: {reason}");
            with_attrs(py, ControlError::new_err(msg), joint, Some(setting), None)
        }
        CoreControlError::Length {
            what,
            expected,
            got,
        } => {
            let setting = matches!(
                what,
                "gains" | "max_velocity" | "max_acceleration" | "max_torque" | "alarm_error"
            )
            .then_some(what);
            with_attrs(
                py,
                ControlError::new_err(e.to_string()),
                Some(expected.min(got)),
                setting,
                None,
            )
        }
        CoreControlError::NotFinite { joint, .. } => with_attrs(
            py,
            ControlError::new_err(e.to_string()),
            Some(joint),
            None,
            None,
        ),
        CoreControlError::NoInertia { joint, missing } => {
            let setting = if missing.starts_with("gains") {
                "gains"
            } else {
                "max_acceleration"
            };
            with_attrs(
                py,
                ControlError::new_err(e.to_string()),
                Some(joint),
                Some(setting),
                None,
            )
        }
        CoreControlError::Frame { .. } => with_attrs(
            py,
            ControlError::new_err(e.to_string()),
            None,
            Some("frame"),
            None,
        ),
        other => with_attrs(
            py,
            ControlError::new_err(other.to_string()),
            None,
            None,
            None,
        ),
    }
}

/// The joint a fault names, if any.
pub fn fault_joint(r: &FaultReason) -> Option<usize> {
    r.joint()
}

/// Runs `f`, turning a Rust panic (a bug) into `armctl.Error` instead of letting
/// `PanicException` (not an `Exception`) reach the caller.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch(f)?
}

/// Runs `f`, a Rust panic becoming `Err(armctl.Error)`; needs no GIL (the error is made lazily).
pub fn catch<T>(f: impl FnOnce() -> T) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => Ok(r),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(Error::new_err(format!(
                "internal error in armctl (a bug; please report it): {what}"
            )))
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let base = py.get_type::<Error>();
    base.setattr("joint", py.None())?;
    base.setattr("setting", py.None())?;
    m.add("Error", base)?;
    let plan = py.get_type::<PlanError>();
    plan.setattr("kind", py.None())?;
    m.add("PlanError", plan)?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("KinematicsError", py.get_type::<KinematicsError>())?;
    m.add("IkError", py.get_type::<IkError>())?;
    m.add("DynamicsError", py.get_type::<DynamicsError>())?;
    m.add("SimError", py.get_type::<SimError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    let scenario = py.get_type::<ScenarioError>();
    scenario.setattr("file", "")?;
    scenario.setattr("line", 0)?;
    scenario.setattr("column", 0)?;
    scenario.setattr("key", "")?;
    scenario.setattr("kind", py.None())?;
    m.add("ScenarioError", scenario)?;
    m.add("FileError", file_error_type(py)?)?;
    Ok(())
}
