//! `Log`: what `simulate` recorded, tick by tick.

use super::*;

/// What `simulate` recorded, one row per tick. Every field is a numpy array: `time` and
/// `measurement_time` (s), `state` (uint8 codes into `state_names`) and `switched` (bool) have
/// shape `(ticks,)`; the rest `(ticks, dof)`:
///
/// * `measured_position` (rad), `measured_velocity` (rad/s): what the controller read;
/// * `planned_position` (rad), `planned_velocity` (rad/s), `planned_acceleration` (rad/s²):
///   the controller's reference;
/// * `integrated_error` (rad), `command` (N·m), `saturation` (+1, −1, 0);
/// * the plant's true state at the command: `link_position` (rad), `link_velocity` (rad/s),
///   `motor_position` (rad), `motor_velocity` (rad/s) (the rotors, in joint units: what
///   motor-side sensors see, unquantised), `drive_torque` (N·m).
///
/// `events` is the run's events (`armctl.Event`s, as `Controller.events`); `sensor_side` is the plant's
/// ("motor" or "link"). `write_csv` and `write_mcap` write it as `armctl run` writes its log.
#[pyclass(module = "armctl", name = "Log", frozen)]
pub struct Log {
    pub(crate) run: Run,
    pub(super) side: SensorSide,
    /// What the log files say about the run: the arm, its joints, the period, other facts.
    pub(crate) header: LogHeader,
    /// The tick (index into `run.ticks`) each event of `run.events` was raised in.
    pub(crate) event_ticks: Vec<u64>,
    /// Plant time at which each command was computed, s: `(ticks,)`.
    #[pyo3(get)]
    pub(super) time: Py<PyArray1<f64>>,
    /// Time of the reading the controller used, s: `(ticks,)`.
    #[pyo3(get)]
    pub(super) measurement_time: Py<PyArray1<f64>>,
    /// Measured joint positions the controller read, rad: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) measured_position: Py<PyArray2<f64>>,
    /// Measured joint velocities the controller read, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) measured_velocity: Py<PyArray2<f64>>,
    /// The controller's reference position, rad: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) planned_position: Py<PyArray2<f64>>,
    /// The controller's reference velocity, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) planned_velocity: Py<PyArray2<f64>>,
    /// The controller's reference acceleration, rad/s²: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) planned_acceleration: Py<PyArray2<f64>>,
    /// Integrated velocity error (planned minus measured position), rad: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) integrated_error: Py<PyArray2<f64>>,
    /// Torque commands, N·m: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) command: Py<PyArray2<f64>>,
    /// Whether each command was clamped at what the drive can deliver (+1 upper, −1 lower, 0 inside; the limit in N·m): `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) saturation: Py<PyArray2<f64>>,
    /// The controller's state after each tick as codes (dimensionless, uint8: `(ticks,)`): the
    /// `code`s of `armctl.ControlState` (0 IDLE, 1 MOVING, 2 HOVERING, 3 HOLDING, 4 FAULT), the
    /// indices into `state_names`; `ControlState.from_code(c)` is a code's member.
    #[pyo3(get)]
    pub(super) state: Py<PyArray1<u8>>,
    /// Whether each tick replaced the reference (bool): `(ticks,)`.
    #[pyo3(get)]
    pub(super) switched: Py<PyArray1<bool>>,
    /// True link positions at the command, rad: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) link_position: Py<PyArray2<f64>>,
    /// True link velocities at the command, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) link_velocity: Py<PyArray2<f64>>,
    /// True rotor positions in joint units (what motor-side sensors see, unquantised), rad: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) motor_position: Py<PyArray2<f64>>,
    /// True rotor velocities in joint units, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) motor_velocity: Py<PyArray2<f64>>,
    /// Torque the drives delivered over each period's last sub-step, N·m: `(ticks, dof)`.
    #[pyo3(get)]
    pub(super) drive_torque: Py<PyArray2<f64>>,
    /// The run's events, as `Controller.events` (`armctl.Event`s with `t` in s, `kind`, …).
    #[pyo3(get)]
    pub(super) events: Py<PyList>,
}

pub(super) fn side_name(s: SensorSide) -> &'static str {
    match s {
        SensorSide::Motor => "motor",
        SensorSide::Link => "link",
    }
}

/// The tick each event was raised in, from the times alone: the first tick at or after the
/// event's time (an event carries the time of the controller update of its tick), the last
/// tick for any later one.
pub(super) fn event_ticks_by_time(run: &Run) -> Vec<u64> {
    let mut k = 0;
    run.events
        .iter()
        .map(|e| {
            while k + 1 < run.ticks.len() && run.ticks[k].time < e.time {
                k += 1;
            }
            k as u64
        })
        .collect()
}

impl Log {
    /// The log of `run`, written with `header`; `event_ticks` the tick each event was raised
    /// in (None: found from the times).
    pub(crate) fn new(
        py: Python<'_>,
        run: Run,
        side: SensorSide,
        header: LogHeader,
        event_ticks: Option<Vec<u64>>,
    ) -> PyResult<Self> {
        let event_ticks = event_ticks.unwrap_or_else(|| event_ticks_by_time(&run));
        debug_assert_eq!(event_ticks.len(), run.events.len());
        let n = run.dof;
        let k = run.ticks.len();
        let col = |f: &dyn Fn(&experiment::Tick) -> f64| -> Py<PyArray1<f64>> {
            PyArray1::from_vec(py, run.ticks.iter().map(f).collect()).unbind()
        };
        let mat = |f: &dyn Fn(&experiment::Tick, usize) -> f64| -> PyResult<Py<PyArray2<f64>>> {
            let mut v = Vec::with_capacity(k * n);
            for t in &run.ticks {
                for j in 0..n {
                    v.push(f(t, j));
                }
            }
            Ok(convert::array2(py, v, k, n)?.unbind())
        };
        Ok(Self {
            time: col(&|t| t.time),
            measurement_time: col(&|t| t.measurement_time),
            measured_position: mat(&|t, j| t.measured_position[j])?,
            measured_velocity: mat(&|t, j| t.measured_velocity[j])?,
            planned_position: mat(&|t, j| t.reference[j].position)?,
            planned_velocity: mat(&|t, j| t.reference[j].velocity)?,
            planned_acceleration: mat(&|t, j| t.reference[j].acceleration)?,
            integrated_error: mat(&|t, j| t.integrated_error[j])?,
            command: mat(&|t, j| t.command[j])?,
            saturation: mat(&|t, j| t.saturation[j])?,
            state: PyArray1::from_vec(py, run.ticks.iter().map(|t| state_code(t.state)).collect())
                .unbind(),
            switched: PyArray1::from_vec(py, run.ticks.iter().map(|t| t.switched).collect())
                .unbind(),
            link_position: mat(&|t, j| t.link_position[j])?,
            link_velocity: mat(&|t, j| t.link_velocity[j])?,
            motor_position: mat(&|t, j| t.motor_position[j])?,
            motor_velocity: mat(&|t, j| t.motor_velocity[j])?,
            drive_torque: mat(&|t, j| t.drive_torque[j])?,
            events: event_list(py, &run.events, n)?.unbind(),
            run,
            side,
            header,
            event_ticks,
        })
    }
}

#[pymethods]
impl Log {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.run.dof
    }
    /// The names of the codes in `state`: ("idle", "moving", "hovering", "holding", "fault").
    #[getter]
    fn state_names(&self) -> [&'static str; 5] {
        STATE_NAMES
    }
    /// The state of each tick as a list of `armctl.ControlState` members (each equal to its
    /// name: "idle", "moving", …; one per tick of `time`, s).
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let members = STATE_NAMES
            .iter()
            .map(|s| results::control_state(py, s))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(
            py,
            self.run
                .ticks
                .iter()
                .map(|t| &members[state_code(t.state) as usize]),
        )
    }
    /// The side the plant's sensors are on: "motor" or "link".
    #[getter]
    fn sensor_side(&self) -> &'static str {
        side_name(self.side)
    }
    fn __len__(&self) -> usize {
        self.run.ticks.len()
    }
    fn __repr__(&self) -> String {
        let dur = match (self.run.ticks.first(), self.run.ticks.last()) {
            (Some(a), Some(b)) => b.time - a.time,
            _ => 0.0,
        };
        format!(
            "Log(ticks={}, dof={}, duration={dur} s, events={})",
            self.run.ticks.len(),
            self.run.dof,
            self.run.events.len()
        )
    }
}
