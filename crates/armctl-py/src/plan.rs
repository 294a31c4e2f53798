#![allow(clippy::type_complexity)]
//! Python bindings of `armctl::plan`: `plan(...)`, a reusable `Planner` and the `Trajectory` it
//! returns (refusals raise `armctl.PlanError`, see `errors.rs`). Every call goes through the core's run-time
//! joint-count entry (`plan_any_dof_into`), up to `armctl::MAX_DOF` joints; with `max_jerk` given it
//! plans third order instead (`plan_jerk_any_dof_into`, see `plan_jerk.rs`) and returns a
//! `JerkTrajectory`.

use crate::convert::{self, Expect};
use crate::errors::{self, guard, Domain};
use crate::plan_jerk::{self, PyJerkTrajectory, ThirdOrder};
use armctl::plan::{
    self as core_plan, AnyDofProblem, AnyDofTrajectory, PlanOptions, Shape, Synchronization,
};
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

const MAX_N: usize = MAX_DOF;

/// `"paper"` or `"exact"`; anything else is refused as `domain`'s error naming `sync`.
pub fn parse_sync(py: Python<'_>, s: &str, domain: Domain) -> PyResult<Synchronization> {
    match s {
        "paper" => Ok(Synchronization::Paper),
        "exact" => Ok(Synchronization::Exact),
        _ => Err(domain.setting(
            py,
            "sync",
            None,
            format!("sync must be \"paper\" or \"exact\", not {s:?}"),
        )),
    }
}

/// `"spread"` or `"trapezoid"`; anything else is refused as `domain`'s error naming `shape`.
pub fn parse_shape(py: Python<'_>, s: &str, domain: Domain) -> PyResult<Shape> {
    match s {
        "spread" => Ok(Shape::Spread),
        "trapezoid" => Ok(Shape::Trapezoid),
        _ => Err(domain.setting(
            py,
            "shape",
            None,
            format!("shape must be \"spread\" or \"trapezoid\", not {s:?}"),
        )),
    }
}

/// The word `parse_sync` reads as `s`.
pub(crate) fn sync_name(s: Synchronization) -> &'static str {
    match s {
        Synchronization::Paper => "paper",
        Synchronization::Exact => "exact",
    }
}

/// The word `parse_shape` reads as `s`.
pub(crate) fn shape_name(s: Shape) -> &'static str {
    match s {
        Shape::Spread => "spread",
        Shape::Trapezoid => "trapezoid",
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
    min_velocity: Option<&Bound<'_, PyAny>>,
    min_acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<AnyDofProblem> {
    let d = Domain::Plan;
    let p = convert::vector(position, "position", Expect::Any, d)?;
    let n = p.len();
    let like = Expect::Like("position", n);
    let mut inp = AnyDofProblem::new(0);
    inp.dof = n;
    inp.position = *p.as_array();
    inp.velocity = *convert::vector(velocity, "velocity", like, d)?.as_array();
    inp.target_position = *convert::vector(target_position, "target_position", like, d)?.as_array();
    inp.target_velocity = *convert::vector(target_velocity, "target_velocity", like, d)?.as_array();
    inp.max_velocity = *convert::vector(max_velocity, "max_velocity", like, d)?.as_array();
    inp.max_acceleration =
        *convert::vector(max_acceleration, "max_acceleration", like, d)?.as_array();
    if let Some(m) = min_velocity.filter(|m| !m.is_none()) {
        inp.min_velocity = Some(*convert::vector(m, "min_velocity", like, d)?.as_array());
    }
    if let Some(m) = min_acceleration.filter(|m| !m.is_none()) {
        inp.min_acceleration = Some(*convert::vector(m, "min_acceleration", like, d)?.as_array());
    }
    if n == 0 {
        return Err(errors::plan(
            py,
            core_plan::PlanError::NoJoints { joint: 0 },
        ));
    }
    if let Some(lim) = position_limits.filter(|l| !l.is_none()) {
        let (m, rows) = convert::matrix(lim, "position_limits", None, 2, d)?;
        if rows != n {
            return Err(d.err(
                py,
                Some(rows.min(n)),
                format!("position_limits has {rows} joints, position has {n}"),
            ));
        }
        for i in 0..n {
            inp.min_position[i] = m[2 * i];
            inp.max_position[i] = m[2 * i + 1];
        }
    }
    Ok(inp)
}

/// A synchronised plan of up to 12 joints: every joint starts together and arrives together.
/// SI units: positions in rad (m for a prismatic joint), velocities in rad/s, accelerations in
/// rad/s², times in s. Returned by `armctl.plan`, `Planner.plan` and `Controller.move_to`.
#[pyclass(module = "armctl", name = "Trajectory", frozen)]
pub struct PyTrajectory {
    pub(crate) inner: Box<AnyDofTrajectory>,
}

impl PyTrajectory {
    pub fn new(t: AnyDofTrajectory) -> Self {
        Self { inner: Box::new(t) }
    }
}

/// Plans into a trajectory on the heap (no copy of the result).
fn run_plan(py: Python<'_>, inp: &AnyDofProblem, o: &PlanOptions) -> PyResult<PyTrajectory> {
    guard(|| {
        let mut t = Box::<AnyDofTrajectory>::default();
        core_plan::plan_any_dof_into(inp, o, &mut t).map_err(|e| errors::plan(py, e))?;
        Ok(PyTrajectory { inner: t })
    })
}

/// What `plan` returns: a second-order `Trajectory`, or a `JerkTrajectory` where `max_jerk` was
/// given.
#[derive(IntoPyObject)]
pub enum Planned {
    Second(PyTrajectory),
    Third(PyJerkTrajectory),
    Waypoints(crate::waypoints::PlannedWaypoints),
}

/// Plans second order, or third order where `x.max_jerk` is given: the one path of `plan` and
/// `Planner.plan`. Without `max_jerk` a non-zero `acceleration` or `target_acceleration` is
/// refused; with it, the second-order options (`shape`, `daring_fraction`,
/// `forbid_overspeed`) must be at their defaults.
fn plan_either(
    py: Python<'_>,
    inp: &AnyDofProblem,
    o: &PlanOptions,
    x: &ThirdOrder<'_, '_>,
) -> PyResult<Planned> {
    if !x.wanted() {
        if x.phase {
            return Err(Domain::Plan.setting(
                py,
                "phase",
                None,
                "phase synchronisation is planned third order: give max_jerk",
            ));
        }
        plan_jerk::refuse_accelerations(py, x, inp.dof)?;
        return run_plan(py, inp, o).map(Planned::Second);
    }
    plan_jerk::refuse_second_order_options(py, o)?;
    let p = plan_jerk::problem(inp, x)?;
    plan_jerk::run(py, &p, o.synchronization, o.reject_illogical, x.phase).map(Planned::Third)
}

fn bools<'py>(py: Python<'py>, v: &[bool]) -> Bound<'py, PyArray1<bool>> {
    PyArray1::from_slice(py, v)
}

#[pymethods]
impl PyTrajectory {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// Common duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// Each joint's own minimum time, s: a float array of `dof` entries.
    #[getter]
    fn min_durations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.min_durations())
    }
    /// Each joint's blocked interval of durations `(start s, end s)` that it cannot take, or
    /// None: a list of `dof` entries.
    #[getter]
    fn blocked_intervals(&self) -> Vec<Option<(f64, f64)>> {
        self.inner.blocked_intervals().to_vec()
    }
    /// Final positions, rad (m): a float array.
    #[getter]
    fn final_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut b = [0.0; MAX_N];
        for (o, p) in b.iter_mut().zip(self.inner.profiles()) {
            *o = p.final_position();
        }
        PyArray1::from_slice(py, &b[..self.inner.dof()])
    }
    /// Final velocities each joint really ends with, rad/s (m/s): a float array.
    #[getter]
    fn final_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut b = [0.0; MAX_N];
        for (o, p) in b.iter_mut().zip(self.inner.profiles()) {
            *o = p.final_velocity();
        }
        PyArray1::from_slice(py, &b[..self.inner.dof()])
    }
    /// Which joints gave up final velocity: a bool array.
    #[getter]
    fn relaxed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        bools(py, self.inner.relaxed())
    }
    /// Whether any joint moves faster than `daring_fraction` of its velocity limit.
    #[getter]
    fn daring(&self) -> bool {
        self.inner.daring()
    }
    /// Per joint: moves faster than `daring_fraction` of its velocity limit (a bool array).
    #[getter]
    fn daring_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        bools(py, self.inner.daring_joints())
    }
    /// Per joint: faster than both its start and final velocities where `forbid_overspeed`
    /// could not keep that band (a bool array; all false with the option off).
    #[getter]
    fn overspeed_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        bools(py, self.inner.overspeed_joints())
    }
    /// Whether the paper policy had to lengthen the time-to-go.
    #[getter]
    fn extended(&self) -> bool {
        self.inner.extended()
    }
    /// Lowest and highest position of each joint during the motion, rad (m): a `(dof, 2)`
    /// float array of `[min, max]`.
    #[getter]
    fn position_extrema<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<f64> = self
            .inner
            .profiles()
            .iter()
            .flat_map(|p| {
                let (lo, hi) = p.position_extrema();
                [lo, hi]
            })
            .collect();
        convert::array2(py, v, self.inner.dof(), 2)
    }
    /// State at time `t` (s from the start): `(position rad, velocity rad/s, acceleration
    /// rad/s²)`, float arrays of `dof` entries. Before the start the plan holds its start state
    /// (its position and velocity, no acceleration); after the end it goes on at its final
    /// velocity. A NaN time raises `PlanError` (kind
    /// "invalid_input").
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
        self.state_at(py, t, &mut s)?;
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
    /// States at the times `ts` (s; any 1-D sequence or array): `(P rad, V rad/s, A rad/s²)`,
    /// float arrays of shape `(len(ts), dof)`. A NaN time raises `PlanError`.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        ts: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let ts = convert::values(ts, "ts", Domain::Plan)?;
        let n = self.dof();
        let m = ts.len();
        let (mut p, mut v, mut a) = (vec![0.0; m * n], vec![0.0; m * n], vec![0.0; m * n]);
        let mut s = [core_plan::JointState::default(); MAX_N];
        for (k, &t) in ts.iter().enumerate() {
            self.state_at(py, t, &mut s)?;
            for (i, j) in s[..n].iter().enumerate() {
                p[k * n + i] = j.position;
                v[k * n + i] = j.velocity;
                a[k * n + i] = j.acceleration;
            }
        }
        Ok((
            convert::array2(py, p, m, n)?,
            convert::array2(py, v, m, n)?,
            convert::array2(py, a, m, n)?,
        ))
    }
    /// One joint's constant-acceleration segments: a `(k, 4)` float array of rows
    /// `[start_time s, position rad, velocity rad/s, acceleration rad/s²]`. A joint out of range
    /// raises `PlanError` (kind "invalid_input").
    fn segments<'py>(&self, py: Python<'py>, joint: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let Some(p) = self.inner.profile(joint) else {
            return Err(Domain::Plan.err(
                py,
                Some(joint),
                format!(
                    "joint {joint} does not exist: the plan has {} joints",
                    self.dof()
                ),
            ));
        };
        let v: Vec<f64> = p
            .segments()
            .iter()
            .flat_map(|s| [s.start_time, s.position, s.velocity, s.acceleration])
            .collect();
        convert::array2(py, v, p.segments().len(), 4)
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Trajectory(dof={}, duration={})",
            self.dof(),
            convert::py_repr(py, self.duration())
        )
    }
}

impl PyTrajectory {
    /// The state at `t` (s) into `out`: before the start the start state held, its acceleration
    /// zero (the core samples the first segment's there: a start state of (p0, v0) asks for
    /// none).
    fn state_at(
        &self,
        py: Python<'_>,
        t: f64,
        out: &mut [core_plan::JointState; MAX_N],
    ) -> PyResult<()> {
        self.inner
            .try_at_into(t, out)
            .map_err(|e| errors::plan(py, e))?;
        if t < 0.0 {
            for s in &mut out[..self.inner.dof()] {
                s.acceleration = 0.0;
            }
        }
        Ok(())
    }
}

fn options(
    py: Python<'_>,
    sync: &str,
    shape: &str,
    daring_fraction: f64,
    reject_illogical: bool,
    forbid_overspeed: bool,
) -> PyResult<PlanOptions> {
    Ok(PlanOptions {
        synchronization: parse_sync(py, sync, Domain::Plan)?,
        shape: parse_shape(py, shape, Domain::Plan)?,
        daring_fraction,
        reject_illogical,
        forbid_overspeed,
    })
}

/// A reusable planner: options parsed once, then `plan(...)` per call (the lean path).
///
/// `Planner(sync="paper", shape="spread", daring_fraction=0.8, reject_illogical=True,
/// forbid_overspeed=False)`: the options of `armctl.plan`. A bad `sync` or `shape` raises
/// `PlanError` (kind "invalid_input", `.setting` naming it).
#[pyclass(module = "armctl", name = "Planner", frozen)]
pub struct PyPlanner {
    options: PlanOptions,
}

#[pymethods]
impl PyPlanner {
    #[new]
    #[pyo3(signature = (sync="paper", shape="spread", daring_fraction=0.8, reject_illogical=true, forbid_overspeed=false))]
    fn new(
        py: Python<'_>,
        sync: &str,
        shape: &str,
        daring_fraction: f64,
        reject_illogical: bool,
        forbid_overspeed: bool,
    ) -> PyResult<Self> {
        Ok(Self {
            options: options(
                py,
                sync,
                shape,
                daring_fraction,
                reject_illogical,
                forbid_overspeed,
            )?,
        })
    }

    /// Plans one motion with this planner's options (arguments as `armctl.plan`: positions
    /// rad, velocities rad/s, accelerations rad/s²; `min_velocity`, `min_acceleration`: None
    /// for symmetric limits, or one negative lower limit per joint): a `Trajectory`; with
    /// `max_jerk` (rad/s³, one per joint) a third-order `JerkTrajectory` from `acceleration` to
    /// `target_acceleration` (rad/s²; None: zero), for which the planner's `shape`,
    /// `daring_fraction` and `forbid_overspeed` must be their defaults; `phase=True` as in
    /// `armctl.plan`. Raises `PlanError`.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (position, velocity, target_position, target_velocity, max_velocity, max_acceleration, position_limits=None, min_velocity=None, min_acceleration=None, *, acceleration=None, target_acceleration=None, max_jerk=None, phase=false))]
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
        min_velocity: Option<&Bound<'_, PyAny>>,
        min_acceleration: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        target_acceleration: Option<&Bound<'_, PyAny>>,
        max_jerk: Option<&Bound<'_, PyAny>>,
        phase: bool,
    ) -> PyResult<Planned> {
        let inp = gather(
            py,
            position,
            velocity,
            target_position,
            target_velocity,
            max_velocity,
            max_acceleration,
            position_limits,
            min_velocity,
            min_acceleration,
        )?;
        plan_either(
            py,
            &inp,
            &self.options,
            &ThirdOrder {
                acceleration,
                target_acceleration,
                max_jerk,
                phase,
            },
        )
    }

    /// Its options, as the call that makes the same planner: `Planner(sync='paper',
    /// shape='spread', daring_fraction=0.8, reject_illogical=True, forbid_overspeed=False)`.
    fn __repr__(&self, py: Python<'_>) -> String {
        let o = &self.options;
        format!(
            "Planner(sync={}, shape={}, daring_fraction={}, reject_illogical={}, forbid_overspeed={})",
            convert::py_repr(py, sync_name(o.synchronization)),
            convert::py_repr(py, shape_name(o.shape)),
            convert::py_repr(py, o.daring_fraction),
            convert::py_repr(py, o.reject_illogical),
            convert::py_repr(py, o.forbid_overspeed)
        )
    }
}

/// Plans a synchronised, acceleration-limited motion of 1 to 12 joints from `position` (rad)
/// moving at `velocity` (rad/s) to `target_position` (rad) arriving at `target_velocity`
/// (rad/s), within `max_velocity` (rad/s) and `max_acceleration` (rad/s²); returns a
/// `Trajectory`. Every vector is a list, tuple or 1-D array (any real dtype, strided or not)
/// with one entry per joint.
///
/// `position_limits`: None (unbounded) or a `(dof, 2)` sequence of `[min, max]` per joint (rad).
/// `sync`: "paper" (time-to-go = slowest joint; others may give up final velocity) or "exact"
/// (final states exactly; Ruckig's `Time` synchronisation). `shape`: "spread" or "trapezoid".
/// `daring_fraction`: a joint faster than this fraction of its velocity limit is flagged daring.
/// `reject_illogical`: refuse calls that need a joint to overshoot and come back.
/// `forbid_overspeed`: the paper's "do not permit overspeeding" (see `overspeed_joints`).
/// `min_velocity` (rad/s), `min_acceleration` (rad/s²): per-direction lower limits, one negative
/// number per joint (gravity helps a joint one way and hinders it the other); None (default):
/// −`max_velocity` and −`max_acceleration`. The velocity then stays in [`min_velocity`,
/// `max_velocity`] and the acceleration in [`min_acceleration`, `max_acceleration`]; a lower
/// limit that is not negative raises `PlanError` (kind "invalid_input").
///
/// Third order (jerk-limited): with `max_jerk` (rad/s³, one positive limit per joint) each
/// joint goes from `position`, `velocity` and `acceleration` (rad/s²; None: zero) to
/// `target_position`, `target_velocity` and `target_acceleration` (rad/s²; None: zero) with a
/// continuous acceleration, its velocity within [`min_velocity`, `max_velocity`], its
/// acceleration within [`min_acceleration`, `max_acceleration`] and its jerk within
/// ±`max_jerk`; it returns a `JerkTrajectory`. `sync` "exact" is Ruckig's `Time`
/// synchronisation (every joint arrives on its target at the common duration); "paper" keeps
/// the slowest joint's minimum time where the others can take it by giving up part of their
/// final velocity and acceleration (`relaxed`), and else takes the exact duration (`extended`).
/// `phase=True` (third order only): where every start and target velocity and acceleration
/// lies along the displacement (each joint's the same multiple of its own; from rest to rest,
/// say), every joint follows the straight line from its start to its target in joint space at
/// the time-optimal pace the tightest joint allows along it (Ruckig's `Phase`
/// synchronisation; `JerkTrajectory.phase_synchronized`); where they do not, `sync` decides.
/// `waypoints` (a sequence of position vectors, rad, at most 32; with `waypoint_velocities` as
/// in `plan_waypoints`): the movement through them, a `WaypointTrajectory` (a
/// `JerkWaypointTrajectory` with `max_jerk`), exactly as `plan_waypoints` makes it; its
/// sections are exact plans that may pass a waypoint and come back, so `sync` other than
/// "exact", `reject_illogical=True` and `phase=True` are refused with it (`sync` and
/// `reject_illogical` default to None: "paper" and True for a single move).
/// Third order has no `shape`, daring joints or overspeed band: `shape`, `daring_fraction` and
/// `forbid_overspeed` other than their defaults are refused with `max_jerk` (PlanError,
/// `.setting` naming the option), never ignored. Without `max_jerk`, an `acceleration` or
/// `target_acceleration` other than zero is refused the same way (second order has no
/// acceleration state to start or end with).
///
/// Raises `PlanError` (a `ValueError`) with `.joint` (None for an option out of range) and
/// `.kind`; more than 12 joints, or vectors of different lengths, are refused the same way.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (position, velocity, target_position, target_velocity, max_velocity, max_acceleration, position_limits=None, sync=None, shape="spread", daring_fraction=0.8, reject_illogical=None, forbid_overspeed=false, min_velocity=None, min_acceleration=None, *, acceleration=None, target_acceleration=None, max_jerk=None, phase=false, waypoints=None, waypoint_velocities=None))]
fn plan(
    py: Python<'_>,
    position: &Bound<'_, PyAny>,
    velocity: &Bound<'_, PyAny>,
    target_position: &Bound<'_, PyAny>,
    target_velocity: &Bound<'_, PyAny>,
    max_velocity: &Bound<'_, PyAny>,
    max_acceleration: &Bound<'_, PyAny>,
    position_limits: Option<&Bound<'_, PyAny>>,
    sync: Option<&str>,
    shape: &str,
    daring_fraction: f64,
    reject_illogical: Option<bool>,
    forbid_overspeed: bool,
    min_velocity: Option<&Bound<'_, PyAny>>,
    min_acceleration: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    target_acceleration: Option<&Bound<'_, PyAny>>,
    max_jerk: Option<&Bound<'_, PyAny>>,
    phase: bool,
    waypoints: Option<&Bound<'_, PyAny>>,
    waypoint_velocities: Option<&Bound<'_, PyAny>>,
) -> PyResult<Planned> {
    let third = ThirdOrder {
        acceleration,
        target_acceleration,
        max_jerk,
        phase,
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
        min_velocity,
        min_acceleration,
    )?;
    if let Some(w) = waypoints.filter(|w| !w.is_none()) {
        // the sections of a waypoint plan are exact and may pass a waypoint and come back:
        // what says otherwise is refused, not ignored
        let refuse = |setting: &str, why: &str| {
            Err(Domain::Plan.setting(py, setting, None, format!("{why} with waypoints: every section is planned exactly, illogical calls allowed")))
        };
        if sync.is_some_and(|s| s != "exact") {
            return refuse("sync", "only \"exact\" is taken");
        }
        if reject_illogical == Some(true) {
            return refuse("reject_illogical", "True is not taken");
        }
        if phase {
            return refuse("phase", "phase synchronisation is not taken");
        }
        let o = options(py, "exact", shape, daring_fraction, false, forbid_overspeed)?;
        let wo = crate::waypoints::WaypointOptions {
            shape: o.shape,
            daring_fraction: o.daring_fraction,
            forbid_overspeed: o.forbid_overspeed,
            ..Default::default()
        };
        return crate::waypoints::through(py, &inp, w, waypoint_velocities, wo, &third)
            .map(Planned::Waypoints);
    }
    if waypoint_velocities.is_some_and(|v| !v.is_none()) {
        return Err(Domain::Plan.setting(
            py,
            "waypoint_velocities",
            None,
            "waypoint_velocities without waypoints",
        ));
    }
    let o = options(
        py,
        sync.unwrap_or("paper"),
        shape,
        daring_fraction,
        reject_illogical.unwrap_or(true),
        forbid_overspeed,
    )?;
    plan_either(py, &inp, &o, &third)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyPlanner>()?;
    plan_jerk::register(m)?;
    Ok(())
}
