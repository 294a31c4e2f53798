//! Python bindings of the third-order (jerk-limited) planner, `armctl::plan::plan_jerk_any_dof_into`:
//! what `armctl.plan(..., max_jerk=...)` and `Planner.plan(..., max_jerk=...)` run, and the
//! `JerkTrajectory` they return. Refusals raise `armctl.PlanError` through `errors::plan`, so
//! they name the joint; the binding's own refusals (an option third order has no use for, an
//! acceleration given to the second-order planner) name the keyword argument in `.setting`.

use crate::convert::{self, Expect};
use crate::errors::{self, guard, Domain};
use crate::plan::{shape_name, sync_name};
use armctl::plan::{
    self as core_plan, AnyDofJerkProblem, AnyDofJerkTrajectory, AnyDofProblem, JerkOptions,
    JerkState, PlanOptions, Synchronization,
};
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

const MAX_N: usize = MAX_DOF;

/// The start and target accelerations and jerk limits of a call (each `None` when not given).
#[derive(Clone, Copy)]
pub struct ThirdOrder<'a, 'py> {
    pub acceleration: Option<&'a Bound<'py, PyAny>>,
    pub target_acceleration: Option<&'a Bound<'py, PyAny>>,
    pub max_jerk: Option<&'a Bound<'py, PyAny>>,
    /// Phase synchronisation asked (`phase=True`).
    pub phase: bool,
}

impl ThirdOrder<'_, '_> {
    /// Whether third order was asked for (`max_jerk` given and not None).
    pub fn wanted(&self) -> bool {
        self.max_jerk.is_some_and(|m| !m.is_none())
    }
}

/// Without `max_jerk`: the second-order planner has no acceleration state, so a start or target
/// acceleration other than zero is refused (naming the argument and the first joint at fault)
/// rather than dropped. All-zero vectors (and None) are accepted: they say what second order
/// assumes anyway.
pub fn refuse_accelerations(py: Python<'_>, x: &ThirdOrder<'_, '_>, n: usize) -> PyResult<()> {
    let like = Expect::Like("position", n);
    for (name, v) in [
        ("acceleration", x.acceleration),
        ("target_acceleration", x.target_acceleration),
    ] {
        let Some(v) = convert::optional_vector(v, name, like, Domain::Plan)? else {
            continue;
        };
        if let Some((i, a)) = v.iter().enumerate().find(|(_, a)| **a != 0.0) {
            return Err(Domain::Plan.setting(
                py,
                name,
                Some(i),
                format!(
                    "joint {i}: {name} is {a} rad/s² but max_jerk is not given: second-order planning has no \
                     acceleration state (its acceleration steps at every corner), so it cannot start or end with \
                     one; give max_jerk (rad/s³, one per joint) to plan third order, or leave {name} out"
                ),
            ));
        }
    }
    Ok(())
}

/// With `max_jerk`: the second-order options that mean nothing in third order must be at their
/// defaults (refused, naming the option, rather than silently ignored).
pub fn refuse_second_order_options(py: Python<'_>, o: &PlanOptions) -> PyResult<()> {
    let d = PlanOptions::default();
    if o.shape != d.shape {
        return Err(Domain::Plan.setting(
            py,
            "shape",
            None,
            format!(
                "shape={:?} with max_jerk: third-order profiles are jerk-limited and have no shape to choose; \
                 leave shape at its default {:?}",
                shape_name(o.shape),
                shape_name(d.shape)
            ),
        ));
    }
    if o.daring_fraction.to_bits() != d.daring_fraction.to_bits() {
        return Err(Domain::Plan.setting(
            py,
            "daring_fraction",
            None,
            format!(
                "daring_fraction={} with max_jerk: the third-order planner flags no daring joints; leave \
                 daring_fraction at its default {}",
                o.daring_fraction, d.daring_fraction
            ),
        ));
    }
    if o.forbid_overspeed != d.forbid_overspeed {
        return Err(Domain::Plan.setting(
            py,
            "forbid_overspeed",
            None,
            "forbid_overspeed=True with max_jerk: the third-order planner has no overspeed band to keep; leave \
             forbid_overspeed at its default False",
        ));
    }
    Ok(())
}

/// The third-order problem: the second-order one `base` (already read and checked for length)
/// and the accelerations and jerk limits, each checked against `position`'s length. Finiteness
/// and signs are the core's to check (it names the joint).
pub fn problem(base: &AnyDofProblem, x: &ThirdOrder<'_, '_>) -> PyResult<AnyDofJerkProblem> {
    let d = Domain::Plan;
    let n = base.dof;
    let like = Expect::Like("position", n);
    let mut p = AnyDofJerkProblem::new(n);
    p.position = base.position;
    p.velocity = base.velocity;
    p.target_position = base.target_position;
    p.target_velocity = base.target_velocity;
    p.max_velocity = base.max_velocity;
    p.max_acceleration = base.max_acceleration;
    p.min_velocity = base.min_velocity;
    p.min_acceleration = base.min_acceleration;
    p.min_position = base.min_position;
    p.max_position = base.max_position;
    if let Some(v) = convert::optional_vector(x.acceleration, "acceleration", like, d)? {
        p.acceleration = *v.as_array();
    }
    if let Some(v) =
        convert::optional_vector(x.target_acceleration, "target_acceleration", like, d)?
    {
        p.target_acceleration = *v.as_array();
    }
    if let Some(v) = convert::optional_vector(x.max_jerk, "max_jerk", like, d)? {
        p.max_jerk = *v.as_array();
    }
    Ok(p)
}

/// Plans `p` into a trajectory on the heap (no copy of the result).
pub fn run(
    py: Python<'_>,
    p: &AnyDofJerkProblem,
    sync: Synchronization,
    reject_illogical: bool,
    phase: bool,
) -> PyResult<PyJerkTrajectory> {
    guard(|| {
        let mut t = Box::<AnyDofJerkTrajectory>::default();
        let o = JerkOptions {
            synchronization: sync,
            reject_illogical,
            phase,
        };
        core_plan::plan_jerk_any_dof_into(p, &o, &mut t).map_err(|e| errors::plan(py, e))?;
        Ok(PyJerkTrajectory { inner: t, sync })
    })
}

/// A synchronised third-order (jerk-limited) plan of up to 12 joints: the acceleration is
/// continuous, its slope (the jerk) bounded by `max_jerk`. SI units: positions in rad (m for a
/// prismatic joint), velocities in rad/s, accelerations in rad/s², jerks in rad/s³, times in s.
/// Returned by `armctl.plan(..., max_jerk=...)` and `Planner.plan(..., max_jerk=...)`.
#[pyclass(module = "armctl", name = "JerkTrajectory", frozen)]
pub struct PyJerkTrajectory {
    inner: Box<AnyDofJerkTrajectory>,
    sync: Synchronization,
}

impl PyJerkTrajectory {
    /// A plan made elsewhere (a controller's) with the synchronisation it was made with.
    pub(crate) fn new(t: AnyDofJerkTrajectory, sync: Synchronization) -> Self {
        Self {
            inner: Box::new(t),
            sync,
        }
    }

    fn states(&self, py: Python<'_>, t: f64, out: &mut [JerkState; MAX_N]) -> PyResult<()> {
        self.inner
            .try_at_into(t, out)
            .map_err(|e| errors::plan(py, e))
    }

    /// One float per joint from its profile's final state.
    fn finals<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&JerkState) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let n = self.inner.dof();
        let mut b = [0.0; MAX_N];
        for (i, o) in b[..n].iter_mut().enumerate() {
            *o = self
                .inner
                .profile(i)
                .map_or(f64::NAN, |p| f(&p.final_state()));
        }
        PyArray1::from_slice(py, &b[..n])
    }
}

pub(crate) type Four<'py, A> = (Bound<'py, A>, Bound<'py, A>, Bound<'py, A>, Bound<'py, A>);

#[pymethods]
impl PyJerkTrajectory {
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
    /// Each joint's own minimum time, s (a brake from a start beyond the limits included): a
    /// float array of `dof` entries.
    #[getter]
    fn min_durations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.min_durations())
    }
    /// Each joint's blocked intervals of durations `(start s, end s)` past its minimum time that
    /// it cannot take: a list of `dof` lists, each of 0 to 2 tuples.
    #[getter]
    fn blocked_intervals(&self) -> Vec<Vec<(f64, f64)>> {
        self.inner
            .blocked_intervals()
            .iter()
            .map(|b| b.iter().flatten().copied().collect())
            .collect()
    }
    /// Final positions each joint really ends at, rad (m): a float array.
    #[getter]
    fn final_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.finals(py, |s| s.position)
    }
    /// Final velocities each joint really ends with, rad/s (m/s): a float array (a relaxed
    /// joint's is a fraction of its target velocity).
    #[getter]
    fn final_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.finals(py, |s| s.velocity)
    }
    /// Final accelerations each joint really ends with, rad/s² (m/s²): a float array (a relaxed
    /// joint's is the same fraction of its target acceleration as its velocity's).
    #[getter]
    fn final_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.finals(py, |s| s.acceleration)
    }
    /// Which joints gave up part of their final velocity and acceleration (sync "paper"): a bool
    /// array.
    #[getter]
    fn relaxed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, self.inner.relaxed())
    }
    /// Whether the paper policy had to take a duration beyond the slowest joint's minimum time
    /// (a joint could not take it even arriving at rest).
    #[getter]
    fn extended(&self) -> bool {
        self.inner.extended()
    }
    /// Whether it is phase-synchronised (`phase=True`, and the start and target states lie
    /// along the displacement): every joint on the straight line from its start to its target
    /// in joint space (rad), `p_i(t) = p0_i + (pf_i − p0_i)·s(t)`. False where the states do
    /// not allow it (then synchronised as `sync` says) or it was not asked.
    #[getter]
    fn phase_synchronized(&self) -> bool {
        self.inner.phase_synchronized()
    }
    /// The synchronisation it was planned with: "exact" (every joint ends on its target at
    /// `duration`, s) or "paper" (the slowest joint's minimum time, s, where the others can
    /// take it by giving up final velocity and acceleration).
    #[getter]
    fn sync(&self) -> &'static str {
        sync_name(self.sync)
    }
    /// Lowest and highest position of each joint during the motion, rad (m): a `(dof, 2)`
    /// float array of `[min, max]`.
    #[getter]
    fn position_extrema<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.dof();
        let v: Vec<f64> = (0..n)
            .flat_map(|i| {
                let (lo, hi) = self
                    .inner
                    .profile(i)
                    .map_or((f64::NAN, f64::NAN), |p| p.position_extrema());
                [lo, hi]
            })
            .collect();
        convert::array2(py, v, n, 2)
    }
    /// State at time `t` (s from the start): `(position rad, velocity rad/s, acceleration
    /// rad/s², jerk rad/s³)`, float arrays of `dof` entries. Before the start the plan holds its
    /// start state (jerk 0); after the end each joint goes on with its final acceleration held
    /// (jerk 0). A NaN time raises `PlanError` (kind "invalid_input").
    fn at_time<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Four<'py, PyArray1<f64>>> {
        let mut s = [JerkState::default(); MAX_N];
        self.states(py, t, &mut s)?;
        let n = self.inner.dof();
        let mut b = [[0.0; MAX_N]; 4];
        for (i, j) in s[..n].iter().enumerate() {
            b[0][i] = j.position;
            b[1][i] = j.velocity;
            b[2][i] = j.acceleration;
            b[3][i] = j.jerk;
        }
        let a = |k: usize| PyArray1::from_slice(py, &b[k][..n]);
        Ok((a(0), a(1), a(2), a(3)))
    }
    /// States at the times `ts` (s; any 1-D sequence or array): `(P rad, V rad/s, A rad/s²,
    /// J rad/s³)`, float arrays of shape `(len(ts), dof)`. A NaN time raises `PlanError`.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        ts: &Bound<'py, PyAny>,
    ) -> PyResult<Four<'py, PyArray2<f64>>> {
        let ts = convert::values(ts, "ts", Domain::Plan)?;
        let n = self.inner.dof();
        let m = ts.len();
        let mut out = [
            vec![0.0; m * n],
            vec![0.0; m * n],
            vec![0.0; m * n],
            vec![0.0; m * n],
        ];
        let mut s = [JerkState::default(); MAX_N];
        for (k, &t) in ts.iter().enumerate() {
            self.states(py, t, &mut s)?;
            for (i, j) in s[..n].iter().enumerate() {
                out[0][k * n + i] = j.position;
                out[1][k * n + i] = j.velocity;
                out[2][k * n + i] = j.acceleration;
                out[3][k * n + i] = j.jerk;
            }
        }
        let [p, v, a, j] = out;
        Ok((
            convert::array2(py, p, m, n)?,
            convert::array2(py, v, m, n)?,
            convert::array2(py, a, m, n)?,
            convert::array2(py, j, m, n)?,
        ))
    }
    /// One joint's constant-jerk segments: a `(k, 5)` float array of rows `[start_time s,
    /// position rad, velocity rad/s, acceleration rad/s², jerk rad/s³]` (the state at the
    /// segment's start, and its jerk until the next row's start time or `duration`). A joint out
    /// of range raises `PlanError` (kind "invalid_input").
    fn segments<'py>(&self, py: Python<'py>, joint: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let Some(p) = self.inner.profile(joint) else {
            return Err(Domain::Plan.err(
                py,
                Some(joint),
                format!(
                    "joint {joint} does not exist: the plan has {} joints",
                    self.inner.dof()
                ),
            ));
        };
        let v: Vec<f64> = p
            .segments()
            .iter()
            .flat_map(|s| [s.start_time, s.position, s.velocity, s.acceleration, s.jerk])
            .collect();
        convert::array2(py, v, p.segments().len(), 5)
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "JerkTrajectory(dof={}, duration={}, sync={}, extended={}, relaxed={})",
            self.inner.dof(),
            convert::py_repr(py, self.inner.duration()),
            convert::py_repr(py, sync_name(self.sync)),
            convert::py_repr(py, self.inner.extended()),
            convert::py_repr(py, self.inner.relaxed().to_vec())
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJerkTrajectory>()?;
    Ok(())
}
