//! The experiment loop: `simulate`, `ExternalRun`, `evaluate` and the oracle's functions.

use super::*;

pub(super) fn move_from(
    py: Python<'_>,
    item: &Bound<'_, PyAny>,
    index: usize,
    n: usize,
) -> PyResult<Move> {
    let name = |what: &str| format!("moves[{index}].{what}");
    let shape_err = || {
        PyTypeError::new_err(format!(
            "moves[{index}]: a move is a dict {{\"position\": [...], \"velocity\": [...] or None, \"at\": s}} or a tuple (position, velocity, at), not {}",
            repr(item)
        ))
    };
    let (p, v, at) = if let Ok(d) = item.cast::<PyDict>() {
        for k in d.keys() {
            let k: String = k.extract().map_err(|_| shape_err())?;
            if !matches!(k.as_str(), "position" | "velocity" | "at") {
                return Err(PyTypeError::new_err(format!("moves[{index}]: unknown key {k:?} (a move has \"position\", \"velocity\" and \"at\")")));
            }
        }
        let p = d.get_item("position")?.ok_or_else(|| {
            Domain::Control.err(py, None, format!("moves[{index}] has no \"position\""))
        })?;
        (p, d.get_item("velocity")?, d.get_item("at")?)
    } else if item.is_instance_of::<PyTuple>() || item.is_instance_of::<PyList>() {
        let len = item.len()?;
        let first = if len >= 1 {
            Some(item.get_item(0)?)
        } else {
            None
        };
        // a bare position given as the move is a mistake this form would misread
        match first {
            Some(f)
                if (1..=3).contains(&len)
                    && (f.is_instance_of::<PyTuple>()
                        || f.is_instance_of::<PyList>()
                        || f.cast::<numpy::PyUntypedArray>().is_ok()) =>
            {
                let v = if len >= 2 {
                    Some(item.get_item(1)?)
                } else {
                    None
                };
                let at = if len >= 3 {
                    Some(item.get_item(2)?)
                } else {
                    None
                };
                (f, v, at)
            }
            _ => return Err(shape_err()),
        }
    } else {
        return Err(shape_err());
    };
    let position = convert::vector(&p, &name("position"), Expect::Arm(n), Domain::Control)?
        .as_slice()
        .to_vec();
    let velocity = convert::optional_vector(
        v.as_ref(),
        &name("velocity"),
        Expect::Arm(n),
        Domain::Control,
    )?
    .map(|v| v.as_slice().to_vec());
    let at = match at.filter(|a| !a.is_none()) {
        Some(a) => {
            let t = real(py, &a, "at").map_err(|_| {
                Domain::Control.err(
                    py,
                    None,
                    format!("{}: must be a time in s, not {}", name("at"), repr(&a)),
                )
            })?;
            if !(t.is_finite() && t >= 0.0) {
                return Err(Domain::Control.err(
                    py,
                    None,
                    format!(
                        "{} = {t} s is invalid: must be finite and non-negative",
                        name("at")
                    ),
                ));
            }
            t
        }
        None => 0.0,
    };
    Ok(Move {
        at,
        position,
        velocity,
    })
}

pub(crate) fn experiment_err(py: Python<'_>, e: ExperimentError) -> PyErr {
    match e {
        ExperimentError::Sim(s) => errors::sim(py, s),
        ExperimentError::Control(c) => errors::control(py, c),
        ExperimentError::Move { index, reason } => {
            Domain::Control.err(py, None, format!("moves[{index}]: {reason}"))
        }
        ExperimentError::Model(m) => errors::model(py, m),
        e @ (ExperimentError::Mismatch { .. }
        | ExperimentError::Change { .. }
        | ExperimentError::Sink { .. }) => Domain::Control.err(py, None, e.to_string()),
        ExperimentError::Dynamics(d) => errors::dynamics(py, d),
    }
}

/// Run `controller` against `plant`, tick by tick, through the core's experiment loop
/// (`armctl::experiment::run`): each tick the plant's sensors are read, the controller turns the
/// reading into torques, the plant advances one period under them. Returns a `Log`.
///
/// `moves`: a list of moves, each a dict `{"position": [...] rad, "velocity": [...] rad/s or
/// None (at rest), "at": s (plant time it is asked at; default 0)}` or a tuple `(position,
/// velocity, at)` (the last two optional), given to `controller.move_to` at their times (after
/// its first update). `duration`: None stops 0.3 s after the last move is held (or the
/// controller faults), at most 30 s (the core's `RunOptions::default()`); a number runs exactly
/// that long (s).
///
/// The plant and the controller must have the same joints and period. The controller's events
/// of the run are added to `controller.events` as well. A move the planner refuses at its time
/// raises `PlanError` and ends the run (the plant and controller keep the state they reached,
/// and the partial log is lost); bad arguments raise `ControlError` / `SimError`.
#[pyfunction]
#[pyo3(signature = (plant, controller, moves, duration=None))]
pub(super) fn simulate(
    py: Python<'_>,
    mut plant: PyRefMut<'_, Plant>,
    mut controller: PyRefMut<'_, PyController>,
    moves: &Bound<'_, PyAny>,
    duration: Option<f64>,
) -> PyResult<Log> {
    let n = controller.n();
    if plant.inner.dof() != n {
        return Err(Domain::Control.err(
            py,
            None,
            format!(
                "the plant has {} joints, the controller {n}",
                plant.inner.dof()
            ),
        ));
    }
    let (pdt, cdt) = (plant.inner.config().dt, controller.inner.dt());
    if pdt != cdt {
        return Err(Domain::Control.setting(
            py,
            "dt",
            None,
            format!("the controller's period {cdt} s differs from the plant's {pdt} s"),
        ));
    }
    let list = parse_moves(py, moves, n)?;
    let options = run_options(py, duration)?;
    let side = plant.inner.config().sensors.side;
    let header = LogHeader::new(controller.inner.model(), cdt);
    let p = &mut plant.inner;
    let c = &mut controller.inner;
    // `experiment::run`'s loop (run_scheduled with no plant changes, bit for bit), keeping the
    // tick each event was raised in, for the log files
    let mut ticks = Vec::with_capacity((options.max_duration / pdt).min(1e6) as usize);
    let mut event_ticks = Vec::new();
    let result = py.detach(|| {
        catch(|| {
            experiment::run_scheduled(p, c, &list, &[], &options, |tick, events| {
                event_ticks.extend(std::iter::repeat_n(ticks.len() as u64, events.len()));
                ticks.push(*tick);
                Ok(())
            })
        })
    });
    controller.drain(py)?;
    let events = result?.map_err(|e| experiment_err(py, e))?;
    let run = Run {
        dof: n,
        ticks,
        events,
    };
    controller.append(py, &run.events)?;
    Log::new(py, run, side, header, Some(event_ticks))
}

/// The experiment loop for a plant armctl does not simulate (MuJoCo, hardware), recorded as
/// `simulate` records a run (the core's `armctl::experiment::ExternalRun`): the caller reads its
/// plant and steps it; each `tick` does the rest of what `simulate` does each period.
///
/// `ExternalRun(controller, moves, duration=None, sensor_side="link")`: `controller` is the
/// `Controller` to run; `moves` and `duration` as `simulate` takes them (the moves' `at` in s of
/// the plant's time; None: stop 0.3 s after the last move is held, at most 30 s); `sensor_side`
/// ("link" or "motor") is where the plant's sensors sit, for the `Log` and `evaluate`.
///
/// Each period, at plant time `t` (s): `command = run.tick(t, position, velocity,
/// link_position, link_velocity, drive_torque)`, apply `command` (N·m) for one controller
/// period, and stop once `run.finished`; `run.log()` is the `Log`. Give moves through `moves`,
/// not `controller.move_to`, for them to be in the log's events.
#[pyclass(module = "armctl", name = "ExternalRun")]
pub struct PyExternalRun {
    pub(super) inner: experiment::ExternalRun,
    pub(super) controller: Py<PyController>,
    pub(super) side: SensorSide,
}

pub(super) fn parse_moves(
    py: Python<'_>,
    moves: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<Vec<Move>> {
    let mut list = Vec::new();
    let items = moves.try_iter().map_err(|_| {
        PyTypeError::new_err(format!(
            "moves must be a list of moves, not {}",
            repr(moves)
        ))
    })?;
    for (i, item) in items.enumerate() {
        list.push(move_from(py, &item?, i, n)?);
    }
    Ok(list)
}

pub(super) fn run_options(py: Python<'_>, duration: Option<f64>) -> PyResult<RunOptions> {
    match duration {
        None => Ok(RunOptions::default()),
        Some(d) if d.is_finite() && d > 0.0 => Ok(RunOptions {
            max_duration: d,
            settle: None,
        }),
        Some(d) => Err(Domain::Sim.setting(
            py,
            "duration",
            None,
            format!("duration = {d} s is invalid: must be finite and positive"),
        )),
    }
}

pub(super) fn parse_side(py: Python<'_>, side: &str) -> PyResult<SensorSide> {
    match side {
        "motor" => Ok(SensorSide::Motor),
        "link" => Ok(SensorSide::Link),
        o => Err(Domain::Sim.setting(
            py,
            "sensor_side",
            None,
            format!("sensor_side must be \"motor\" or \"link\", not {o:?}"),
        )),
    }
}

#[pymethods]
impl PyExternalRun {
    #[new]
    #[pyo3(signature = (controller, moves, duration=None, sensor_side="link"))]
    fn new(
        py: Python<'_>,
        controller: Bound<'_, PyController>,
        moves: &Bound<'_, PyAny>,
        duration: Option<f64>,
        sensor_side: &str,
    ) -> PyResult<Self> {
        let side = parse_side(py, sensor_side)?;
        let options = run_options(py, duration)?;
        let c = controller.borrow();
        let list = parse_moves(py, moves, c.n())?;
        let inner = guard(|| {
            experiment::ExternalRun::new(&c.inner, &list, &options)
                .map_err(|e| experiment_err(py, e))
        })?;
        drop(c);
        Ok(Self {
            inner,
            controller: controller.unbind(),
            side,
        })
    }

    /// One period at plant time `t` (s): the controller updates on the reading — `position`
    /// (rad) and `velocity` (rad/s) taken at `measurement_time` (s; default `t`) — the moves due
    /// are given to it, the tick is recorded with the plant's true state (`link_position` rad,
    /// `link_velocity` rad/s, `drive_torque` N·m delivered over the last step, and the drive
    /// shafts' `motor_position`, `motor_velocity` in joint units, by default the links'), and
    /// the torque command (N·m, a float array) for the next period is returned. A NaN reading
    /// faults the controller (as `Controller.update`); a wrong length raises `ControlError`, a
    /// move the planner refuses `PlanError` (the ticks before stay in the log).
    #[pyo3(signature = (t, position, velocity, link_position, link_velocity, drive_torque, *, motor_position=None, motor_velocity=None, measurement_time=None))]
    #[allow(clippy::too_many_arguments)]
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        position: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        link_position: &Bound<'py, PyAny>,
        link_velocity: &Bound<'py, PyAny>,
        drive_torque: &Bound<'py, PyAny>,
        motor_position: Option<&Bound<'py, PyAny>>,
        motor_velocity: Option<&Bound<'py, PyAny>>,
        measurement_time: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.run().dof;
        if !t.is_finite() {
            return Err(Domain::Control.err(
                py,
                None,
                format!("tick time t = {t} s is not a finite number"),
            ));
        }
        let v = |o: &Bound<'py, PyAny>, what: &str| {
            convert::vector(o, what, Expect::Arm(n), Domain::Control)
        };
        let (p, qd) = (v(position, "position")?, v(velocity, "velocity")?);
        let (lp, lv, dtq) = (
            v(link_position, "link_position")?,
            v(link_velocity, "link_velocity")?,
            v(drive_torque, "drive_torque")?,
        );
        let mp = convert::optional_vector(
            motor_position,
            "motor_position",
            Expect::Arm(n),
            Domain::Control,
        )?
        .unwrap_or(lp);
        let mv = convert::optional_vector(
            motor_velocity,
            "motor_velocity",
            Expect::Arm(n),
            Domain::Control,
        )?
        .unwrap_or(lv);
        let truth = experiment::TrueState {
            link_position: *lp.as_array(),
            link_velocity: *lv.as_array(),
            motor_position: *mp.as_array(),
            motor_velocity: *mv.as_array(),
            drive_torque: *dtq.as_array(),
        };
        let m = Measurement::new(measurement_time.unwrap_or(t), &p, &qd)
            .map_err(|e| Domain::Control.err(py, None, e.to_string()))?;
        let mut c = self.controller.bind(py).borrow_mut();
        let before = self.inner.run().events.len();
        let r = guard(|| {
            self.inner
                .tick(&mut c.inner, t, &m, &truth)
                .map_err(|e| experiment_err(py, e))
        });
        c.append(py, &self.inner.run().events[before..])?;
        Ok(joint_array(py, &r?))
    }

    /// Whether the run has ended: every move given and held (or the controller idle or in
    /// fault) for 0.3 s, or `duration` reached.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// The control period, s (the controller's).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// The run recorded so far, as `simulate` returns it: a `Log` (times in s, positions in
    /// rad, velocities in rad/s, torques in N·m).
    fn log(&self, py: Python<'_>) -> PyResult<Log> {
        let header = LogHeader::new(self.controller.borrow(py).inner.model(), self.inner.dt());
        Log::new(py, self.inner.run().clone(), self.side, header, None)
    }

    fn __len__(&self) -> usize {
        self.inner.run().ticks.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "ExternalRun(ticks={}, dt={}, finished={})",
            self.inner.run().ticks.len(),
            self.inner.dt(),
            self.inner.finished()
        )
    }
}

/// Judge a `Log` on the plant's true state (the core's `experiment::metrics::evaluate`): a joint
/// has settled at the first tick after which its drive shaft (the sensed side: the rotor when
/// the sensors sit behind backlash) stays within `position_tolerance` (rad) of `target` (rad)
/// and below `velocity_tolerance` (rad/s) until the end; the run completes when every joint
/// settles. `start` (rad; default: the shaft positions of the first tick) tells which joints
/// move; `sensor_side` ("motor" or "link"; default the log's).
///
/// Returns an `armctl.Evaluation` (`to_dict()` the earlier dict): `completed` (bool), `settle_time` (s from the first tick, per joint, None
/// where it did not), `completion_time` and `arrival_spread` (s or None), `final_error`,
/// `final_link_error` (rad), `final_speed` (rad/s), `worst_tracking_error`, `overshoot` (rad),
/// `alarms`, `replans`, `largest_switch_step`, `largest_ordinary_step` (N·m per tick).
#[pyfunction]
#[pyo3(signature = (log, target, start=None, sensor_side=None, position_tolerance=1e-3, velocity_tolerance=0.01))]
pub(super) fn evaluate<'py>(
    py: Python<'py>,
    log: PyRef<'py, Log>,
    target: &Bound<'py, PyAny>,
    start: Option<&Bound<'py, PyAny>>,
    sensor_side: Option<&str>,
    position_tolerance: f64,
    velocity_tolerance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let n = log.run.dof;
    let side = match sensor_side {
        None => log.side,
        Some("motor") => SensorSide::Motor,
        Some("link") => SensorSide::Link,
        Some(o) => {
            return Err(Domain::Sim.setting(
                py,
                "sensor_side",
                None,
                format!("sensor_side must be \"motor\" or \"link\", not {o:?}"),
            ))
        }
    };
    for (name, v) in [
        ("position_tolerance", position_tolerance),
        ("velocity_tolerance", velocity_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Domain::Sim.setting(
                py,
                name,
                None,
                format!("{name} = {v} is invalid: must be finite and positive"),
            ));
        }
    }
    let target = convert::vector(target, "target", Expect::Arm(n), Domain::Sim)?;
    if let Some(j) = target.iter().position(|v| !v.is_finite()) {
        return Err(Domain::Sim.err(
            py,
            Some(j),
            format!("joint {j}: target = {} is not finite", target[j]),
        ));
    }
    let start = match convert::optional_vector(start, "start", Expect::Arm(n), Domain::Sim)? {
        Some(s) => *s.as_array(),
        None => match log.run.ticks.first() {
            Some(t) if side == SensorSide::Motor => t.motor_position,
            Some(t) => t.link_position,
            None => [0.0; MAX_DOF],
        },
    };
    let tol = Tolerance {
        position: position_tolerance,
        velocity: velocity_tolerance,
    };
    let o = guard(|| Ok(core_evaluate(&log.run, &start[..n], &target, side, &tol)))?;
    let d = PyDict::new(py);
    d.set_item("completed", o.completed)?;
    d.set_item("settle_time", o.settle_time[..n].to_vec())?;
    d.set_item("completion_time", o.completion_time)?;
    d.set_item("arrival_spread", o.arrival_spread)?;
    d.set_item("final_error", o.final_error)?;
    d.set_item("final_link_error", o.final_link_error)?;
    d.set_item("final_speed", o.final_speed)?;
    d.set_item("worst_tracking_error", o.worst_tracking_error)?;
    d.set_item("overshoot", o.overshoot)?;
    d.set_item("alarms", o.alarms)?;
    d.set_item("replans", o.replans)?;
    d.set_item("largest_switch_step", o.largest_switch_step)?;
    d.set_item("largest_ordinary_step", o.largest_ordinary_step)?;
    results::record(py, "Evaluation", d)
}

pub(super) fn same_joints(py: Python<'_>, plant: &Plant, traj: &PyTrajectory) -> PyResult<()> {
    if plant.inner.dof() != traj.inner.dof() {
        return Err(Domain::Sim.err(
            py,
            None,
            format!(
                "the trajectory has {} joints, the plant {}",
                traj.inner.dof(),
                plant.inner.dof()
            ),
        ));
    }
    Ok(())
}

/// The oracle time of a plan (the core's `experiment::oracle::oracle_time_scale`): the smallest
/// uniform slow-down `k ≥ 1` (dimensionless, to a relative 1e-4) along which the plant's true
/// arm (payload, friction, drives, water included) can follow `trajectory` within its drives'
/// torque and back-EMF limits, checked every plant period; the oracle time is `k ·
/// trajectory.duration` (s). None when not even k = 1000 does.
#[pyfunction]
pub(super) fn oracle_time_scale(
    py: Python<'_>,
    plant: PyRef<'_, Plant>,
    trajectory: PyRef<'_, PyTrajectory>,
) -> PyResult<Option<f64>> {
    same_joints(py, &plant, &trajectory)?;
    let (m, c) = (plant.inner.model(), plant.inner.config());
    guard(|| Ok(oracle::oracle_time_scale(m, c, &trajectory.inner, c.dt)))
}

/// `m_crit` (the core's `experiment::oracle::critical_payload`): the smallest payload mass (kg,
/// to a relative 1e-4) at the flange, with centre of mass `com` (3-vector, m, flange frame) and
/// inertia per kg of mass `inertia` (six components or 3×3, kg·m²/kg; default zero), that makes
/// `trajectory` infeasible for the plant's true arm (its own payload replaced by the candidate).
/// None when even `max_mass` (kg) leaves it feasible; 0.0 when it is infeasible already.
#[pyfunction]
#[pyo3(signature = (plant, trajectory, com=None, inertia=None, max_mass=100.0))]
pub(super) fn critical_payload(
    py: Python<'_>,
    plant: PyRef<'_, Plant>,
    trajectory: PyRef<'_, PyTrajectory>,
    com: Option<&Bound<'_, PyAny>>,
    inertia: Option<&Bound<'_, PyAny>>,
    max_mass: f64,
) -> PyResult<Option<f64>> {
    same_joints(py, &plant, &trajectory)?;
    if !(max_mass.is_finite() && max_mass > 0.0) {
        return Err(Domain::Model.setting(
            py,
            "max_mass",
            None,
            format!("max_mass = {max_mass} kg is invalid: must be finite and positive"),
        ));
    }
    let com = match com.filter(|c| !c.is_none()) {
        Some(c) => convert::fixed::<3>(c, "com", Domain::Model)?,
        None => [0.0; 3],
    };
    let i = match inertia.filter(|i| !i.is_none()) {
        Some(i) => convert::inertia(i, "inertia", Domain::Model)?,
        None => [0.0; 6],
    };
    if com.iter().chain(i.iter()).any(|v| !v.is_finite()) {
        return Err(Domain::Model.err(
            py,
            None,
            format!("com {com:?} m and inertia {i:?} kg·m²/kg must be finite"),
        ));
    }
    let shape = Payload::from_components(1.0, com, i);
    let (m, c) = (plant.inner.model(), plant.inner.config());
    guard(|| {
        Ok(oracle::critical_payload(
            m,
            c,
            &trajectory.inner,
            &shape,
            max_mass,
            c.dt,
        ))
    })
}
