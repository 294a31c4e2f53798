#![allow(clippy::type_complexity)]
//! Python bindings of `armctl::plan::plan_waypoints`: `plan_waypoints(...)` and the
//! `WaypointTrajectory` it returns (its sections are `Trajectory` objects; refusals raise
//! `armctl.PlanError` with `.joint`, `.kind`, and for a waypoint `.waypoint` and `.setting`).

use crate::convert::{self, Expect};
use crate::errors::{self, guard, Domain};
use crate::plan::PyTrajectory;
use crate::plan_jerk::{Four, PyJerkTrajectory};
pub(crate) use armctl::plan::WaypointOptions;
use armctl::plan::{
    self as core_plan, AnyDofJerkProblem, AnyDofProblem, JerkState, JerkWaypointProblem,
    JerkWaypointTrajectory, PlanError, Synchronization, Waypoint, WaypointProblem,
    WaypointTrajectory,
};
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// `PlanError` from the core's refusal, with `.waypoint` and `.setting` (the keyword argument)
/// where it concerns one waypoint.
fn plan_error(py: Python<'_>, e: PlanError) -> PyErr {
    let err = errors::plan(py, e);
    let v = err.value(py);
    let _ = v.setattr("waypoint", e.waypoint());
    let setting = match e {
        PlanError::WaypointLength { quantity, .. }
        | PlanError::WaypointNotFinite { quantity, .. }
        | PlanError::WaypointOutOfRange { quantity, .. } => Some(if quantity == "velocity" {
            "waypoint_velocities"
        } else {
            "waypoints"
        }),
        PlanError::TooManyWaypoints { .. } => Some("waypoints"),
        _ => None,
    };
    if let Some(s) = setting {
        let _ = v.setattr("setting", s);
    }
    err
}

/// A movement through waypoints: sections of synchronised plans, continuous in position and
/// velocity, every waypoint passed exactly at a section boundary. SI units: rad (m), rad/s,
/// rad/s², s. Returned by `armctl.plan_waypoints`.
#[pyclass(module = "armctl", name = "WaypointTrajectory", frozen)]
pub struct PyWaypointTrajectory {
    inner: Box<WaypointTrajectory>,
}

#[pymethods]
impl PyWaypointTrajectory {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// Total duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// The sections in order, as `(start_time s, Trajectory)` pairs; each `Trajectory` runs on
    /// its own clock from 0.
    #[getter]
    fn sections(&self) -> Vec<(f64, PyTrajectory)> {
        self.inner
            .section_start_times()
            .iter()
            .zip(self.inner.sections())
            .map(|(&t, s)| (t, PyTrajectory::new(*s)))
            .collect()
    }
    /// When each waypoint is passed, s: one entry per waypoint.
    #[getter]
    fn waypoint_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.section_start_times()[1..])
    }
    /// The velocities each waypoint is passed with (given or chosen), rad/s: `(waypoints, dof)`.
    #[getter]
    fn waypoint_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        per_waypoint(py, self.inner.waypoint_count(), self.inner.dof(), |w| {
            self.inner.waypoint_velocity(w)
        })
    }
    /// Planner calls the choice of the pass-through velocities made (a count, dimensionless).
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations()
    }
    /// State at time `t` (s from the start): `(position rad, velocity rad/s, acceleration
    /// rad/s²)`, float arrays of `dof` entries. Before the start: the start state; after the
    /// end: the final velocity goes on. A NaN time raises `PlanError` (kind "invalid_input").
    fn at_time<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let (p, v, a) = self.states(py, &[t])?;
        Ok((
            PyArray1::from_slice(py, &p),
            PyArray1::from_slice(py, &v),
            PyArray1::from_slice(py, &a),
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
        let (p, v, a) = self.states(py, &ts)?;
        let (m, n) = (ts.len(), self.inner.dof());
        Ok((
            convert::array2(py, p, m, n)?,
            convert::array2(py, v, m, n)?,
            convert::array2(py, a, m, n)?,
        ))
    }
    /// Duration, joints and waypoints.
    fn __repr__(&self) -> String {
        format!(
            "<WaypointTrajectory dof={} waypoints={} duration={} s>",
            self.inner.dof(),
            self.inner.waypoint_count(),
            self.inner.duration()
        )
    }
}

impl PyWaypointTrajectory {
    fn states(&self, py: Python<'_>, ts: &[f64]) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let n = self.inner.dof();
        let (mut p, mut v, mut a) = (
            Vec::with_capacity(ts.len() * n),
            Vec::with_capacity(ts.len() * n),
            Vec::with_capacity(ts.len() * n),
        );
        let mut s = [core_plan::JointState::default(); MAX_DOF];
        for &t in ts {
            if t.is_nan() {
                return Err(errors::plan(
                    py,
                    PlanError::NotFinite {
                        joint: 0,
                        quantity: "time",
                        value: t,
                    },
                ));
            }
            self.inner.at_into(t, &mut s);
            for j in &s[..n] {
                p.push(j.position);
                v.push(j.velocity);
                a.push(j.acceleration);
            }
        }
        Ok((p, v, a))
    }
}

/// One row of `dof` values per waypoint (`row(w)`, rad/s or rad/s²) as a `(waypoints, dof)`
/// array.
fn per_waypoint<'py, 'a>(
    py: Python<'py>,
    k: usize,
    n: usize,
    row: impl Fn(usize) -> Option<&'a [f64]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut v = Vec::with_capacity(k * n);
    for w in 0..k {
        v.extend_from_slice(row(w).unwrap_or(&[]));
    }
    convert::array2(py, v, k, n)
}

/// A third-order movement through waypoints: sections of exactly synchronised jerk-limited
/// plans, continuous in position, velocity and acceleration, every waypoint passed exactly at a
/// section boundary. SI units: rad (m), rad/s, rad/s², rad/s³, s. Returned by
/// `armctl.plan_waypoints(..., max_jerk=...)`.
#[pyclass(module = "armctl", name = "JerkWaypointTrajectory", frozen)]
pub struct PyJerkWaypointTrajectory {
    inner: Box<JerkWaypointTrajectory>,
}

#[pymethods]
impl PyJerkWaypointTrajectory {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// Total duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// The sections in order, as `(start_time s, JerkTrajectory)` pairs; each runs on its own
    /// clock from 0.
    #[getter]
    fn sections(&self) -> Vec<(f64, PyJerkTrajectory)> {
        self.inner
            .section_start_times()
            .iter()
            .zip(self.inner.sections())
            .map(|(&t, s)| (t, PyJerkTrajectory::new(*s, Synchronization::Exact)))
            .collect()
    }
    /// When each waypoint is passed, s: one entry per waypoint.
    #[getter]
    fn waypoint_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.section_start_times()[1..])
    }
    /// The velocities each waypoint is passed with (given or chosen), rad/s: `(waypoints, dof)`.
    #[getter]
    fn waypoint_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        per_waypoint(py, self.inner.waypoint_count(), self.inner.dof(), |w| {
            self.inner.waypoint_velocity(w)
        })
    }
    /// The accelerations each waypoint is passed with (chosen), rad/s²: `(waypoints, dof)`.
    #[getter]
    fn waypoint_accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        per_waypoint(py, self.inner.waypoint_count(), self.inner.dof(), |w| {
            self.inner.waypoint_acceleration(w)
        })
    }
    /// Planner calls the choice of the pass-through states made (a count, dimensionless).
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations()
    }
    /// State at time `t` (s from the start): `(position rad, velocity rad/s, acceleration
    /// rad/s², jerk rad/s³)`, float arrays of `dof` entries. A NaN time raises `PlanError`.
    fn at_time<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Four<'py, PyArray1<f64>>> {
        let (p, v, a, j) = self.states(py, &[t])?;
        Ok((
            PyArray1::from_slice(py, &p),
            PyArray1::from_slice(py, &v),
            PyArray1::from_slice(py, &a),
            PyArray1::from_slice(py, &j),
        ))
    }
    /// States at the times `ts` (s): `(P rad, V rad/s, A rad/s², J rad/s³)`, arrays of shape
    /// `(len(ts), dof)`. A NaN time raises `PlanError`.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        ts: &Bound<'py, PyAny>,
    ) -> PyResult<Four<'py, PyArray2<f64>>> {
        let ts = convert::values(ts, "ts", Domain::Plan)?;
        let (p, v, a, j) = self.states(py, &ts)?;
        let (m, n) = (ts.len(), self.inner.dof());
        Ok((
            convert::array2(py, p, m, n)?,
            convert::array2(py, v, m, n)?,
            convert::array2(py, a, m, n)?,
            convert::array2(py, j, m, n)?,
        ))
    }
    /// Duration, joints and waypoints.
    fn __repr__(&self) -> String {
        format!(
            "<JerkWaypointTrajectory dof={} waypoints={} duration={} s>",
            self.inner.dof(),
            self.inner.waypoint_count(),
            self.inner.duration()
        )
    }
}

impl PyJerkWaypointTrajectory {
    fn states(
        &self,
        py: Python<'_>,
        ts: &[f64],
    ) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
        let n = self.inner.dof();
        let cap = ts.len() * n;
        let (mut p, mut v, mut a, mut j) = (
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
        );
        let mut s = [JerkState::default(); MAX_DOF];
        for &t in ts {
            if t.is_nan() {
                return Err(errors::plan(
                    py,
                    PlanError::NotFinite {
                        joint: 0,
                        quantity: "time",
                        value: t,
                    },
                ));
            }
            self.inner.at_into(t, &mut s);
            for x in &s[..n] {
                p.push(x.position);
                v.push(x.velocity);
                a.push(x.acceleration);
                j.push(x.jerk);
            }
        }
        Ok((p, v, a, j))
    }
}

/// What `plan_waypoints` returns: second order, or third where `max_jerk` was given.
#[derive(IntoPyObject)]
pub enum PlannedWaypoints {
    Second(PyWaypointTrajectory),
    Third(PyJerkWaypointTrajectory),
}

/// Plans one movement of 1 to 12 joints from `position` (rad) through each of `waypoints` (a
/// sequence of position vectors, rad, or a `(k, dof)` array; at most 32) to `target_position`
/// (rad), within `max_velocity` (rad/s) and `max_acceleration` (rad/s²). Each waypoint is passed
/// exactly, all joints together; the velocities it is passed with are chosen for the least
/// total time unless `waypoint_velocities` gives them (None, or one entry per waypoint: a
/// velocity vector in rad/s, or None to have that waypoint's chosen). `velocity` and
/// `target_velocity` (rad/s; default rest) are the start and final velocities;
/// `position_limits` a `(dof, 2)` sequence of `[min, max]` (rad) or None; `min_velocity`
/// (rad/s) and `min_acceleration` (rad/s²) per-direction lower limits (negative; None:
/// symmetric); `shape` "spread" or "trapezoid" (changes no duration); `sweeps` the descent's
/// sweeps (0 to 8). Returns a `WaypointTrajectory`. Raises `PlanError` with `.joint` and
/// `.kind`, and for a bad waypoint `.waypoint` (its index) and `.setting` ("waypoints" or
/// "waypoint_velocities").
///
/// Third order: with `max_jerk` (rad/s³, one positive limit per joint) every section is a
/// jerk-limited plan, the movement continuous in acceleration too, from `acceleration` to
/// `target_acceleration` (rad/s²; None: zero), the pass-through accelerations chosen as well
/// (after each joint's velocity at a waypoint, its acceleration there); it returns a
/// `JerkWaypointTrajectory`. `shape` other than "spread" is refused with it; without it a
/// nonzero `acceleration` or `target_acceleration` is refused (`PlanError`, `.setting`).
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (position, target_position, waypoints, max_velocity, max_acceleration, velocity=None, target_velocity=None, waypoint_velocities=None, min_velocity=None, min_acceleration=None, position_limits=None, shape="spread", sweeps=4, *, acceleration=None, target_acceleration=None, max_jerk=None))]
fn plan_waypoints(
    py: Python<'_>,
    position: &Bound<'_, PyAny>,
    target_position: &Bound<'_, PyAny>,
    waypoints: &Bound<'_, PyAny>,
    max_velocity: &Bound<'_, PyAny>,
    max_acceleration: &Bound<'_, PyAny>,
    velocity: Option<&Bound<'_, PyAny>>,
    target_velocity: Option<&Bound<'_, PyAny>>,
    waypoint_velocities: Option<&Bound<'_, PyAny>>,
    min_velocity: Option<&Bound<'_, PyAny>>,
    min_acceleration: Option<&Bound<'_, PyAny>>,
    position_limits: Option<&Bound<'_, PyAny>>,
    shape: &str,
    sweeps: usize,
    acceleration: Option<&Bound<'_, PyAny>>,
    target_acceleration: Option<&Bound<'_, PyAny>>,
    max_jerk: Option<&Bound<'_, PyAny>>,
) -> PyResult<PlannedWaypoints> {
    let d = Domain::Plan;
    let p = convert::vector(position, "position", Expect::Any, d)?;
    let n = p.len();
    if n == 0 {
        return Err(errors::plan(py, PlanError::NoJoints { joint: 0 }));
    }
    let like = Expect::Like("position", n);
    let mut pr = AnyDofProblem::new(n);
    pr.position = *p.as_array();
    pr.target_position = *convert::vector(target_position, "target_position", like, d)?.as_array();
    pr.max_velocity = *convert::vector(max_velocity, "max_velocity", like, d)?.as_array();
    pr.max_acceleration =
        *convert::vector(max_acceleration, "max_acceleration", like, d)?.as_array();
    if let Some(v) = convert::optional_vector(velocity, "velocity", like, d)? {
        pr.velocity = *v.as_array();
    }
    if let Some(v) = convert::optional_vector(target_velocity, "target_velocity", like, d)? {
        pr.target_velocity = *v.as_array();
    }
    pr.min_velocity =
        convert::optional_vector(min_velocity, "min_velocity", like, d)?.map(|v| *v.as_array());
    pr.min_acceleration = convert::optional_vector(min_acceleration, "min_acceleration", like, d)?
        .map(|v| *v.as_array());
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
            pr.min_position[i] = m[2 * i];
            pr.max_position[i] = m[2 * i + 1];
        }
    }
    let options = WaypointOptions {
        shape: crate::plan::parse_shape(py, shape, d)?,
        sweeps,
        ..Default::default()
    };
    let third = crate::plan_jerk::ThirdOrder {
        acceleration,
        target_acceleration,
        max_jerk,
        phase: false,
    };
    through(py, &pr, waypoints, waypoint_velocities, options, &third)
}

/// The movement of `pr` through `waypoints` (with `waypoint_velocities`), second order or third
/// (`third.max_jerk` given): what `plan_waypoints` and `plan(..., waypoints=...)` return.
pub(crate) fn through(
    py: Python<'_>,
    pr: &AnyDofProblem,
    waypoints: &Bound<'_, PyAny>,
    waypoint_velocities: Option<&Bound<'_, PyAny>>,
    options: WaypointOptions,
    third: &crate::plan_jerk::ThirdOrder<'_, '_>,
) -> PyResult<PlannedWaypoints> {
    let d = Domain::Plan;
    let n = pr.dof;
    let pr = *pr;
    let items: Vec<Bound<'_, PyAny>> = waypoints.try_iter()?.collect::<PyResult<_>>()?;
    if items.len() > core_plan::MAX_WAYPOINTS {
        return Err(plan_error(
            py,
            PlanError::TooManyWaypoints {
                joint: 0,
                got: items.len(),
                max: core_plan::MAX_WAYPOINTS,
            },
        ));
    }
    let vels: Option<Vec<Bound<'_, PyAny>>> = match waypoint_velocities.filter(|v| !v.is_none()) {
        Some(v) => Some(v.try_iter()?.collect::<PyResult<_>>()?),
        None => None,
    };
    if let Some(v) = &vels {
        if v.len() != items.len() {
            return Err(d.setting(
                py,
                "waypoint_velocities",
                None,
                format!(
                    "waypoint_velocities has {} entries for {} waypoints",
                    v.len(),
                    items.len()
                ),
            ));
        }
    }
    let mut wps = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let pos = convert::values(item, &format!("waypoints[{i}]"), d)?;
        let vel = match vels.as_ref().map(|v| &v[i]).filter(|v| !v.is_none()) {
            Some(v) => Some(convert::values(v, &format!("waypoint_velocities[{i}]"), d)?),
            None => None,
        };
        wps.push(Waypoint::from_slices(i, n, &pos, vel.as_deref()).map_err(|e| plan_error(py, e))?);
    }
    if !third.wanted() {
        crate::plan_jerk::refuse_accelerations(py, third, n)?;
        return guard(|| {
            let mut out = Box::<WaypointTrajectory>::default();
            let problem = WaypointProblem {
                problem: pr,
                waypoints: &wps,
            };
            core_plan::plan_waypoints(&problem, &options, &mut out)
                .map_err(|e| plan_error(py, e))?;
            Ok(PlannedWaypoints::Second(PyWaypointTrajectory {
                inner: out,
            }))
        });
    }
    if options.shape != WaypointOptions::default().shape {
        return Err(d.setting(py, "shape", None, "shape is not \"spread\": there is no velocity shape to choose in a third-order plan (max_jerk)"));
    }
    let jp: AnyDofJerkProblem = crate::plan_jerk::problem(&pr, third)?;
    guard(|| {
        let mut out = Box::<JerkWaypointTrajectory>::default();
        let problem = JerkWaypointProblem {
            problem: jp,
            waypoints: &wps,
        };
        core_plan::plan_waypoints_jerk(&problem, &options, &mut out)
            .map_err(|e| plan_error(py, e))?;
        Ok(PlannedWaypoints::Third(PyJerkWaypointTrajectory {
            inner: out,
        }))
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_waypoints, m)?)?;
    m.add_class::<PyWaypointTrajectory>()?;
    m.add_class::<PyJerkWaypointTrajectory>()?;
    Ok(())
}
