//! Run logs and scenario files from Python: `Log.write_csv` and `Log.write_mcap` write a `Log`
//! with the core's sinks (the files `armctl run` writes), and `run_scenario` is `armctl run
//! SCENARIO --out DIR --no-figures`: the scenario read and checked by the command line's own
//! reader (`armctl_cli::scenario`), run by the same loop, its log written by the same sinks
//! with the same header, as it runs.

use crate::control::{experiment_err, Log};
use crate::errors::{self, catch};
use armctl::experiment::{run_scheduled, Run};
use armctl::log::{
    BackgroundRecorder, CsvSink, FlushPolicy, LogError, McapSink, Recorder, RunSink,
};
use armctl_cli::scenario::Scenario;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// A file is written only into a folder that exists (as Python's `open`): a mistyped folder is
/// an error naming the path, not a new tree of folders. (`run_scenario`'s `out` is made, as
/// `armctl run --out` makes it.)
fn folder_of(py: Python<'_>, path: &Path) -> PyResult<()> {
    let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) else {
        return Ok(());
    };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(errors::file(
            py,
            path,
            &std::io::Error::other(format!("{} is not a folder", dir.display())),
        )),
        // the system's error for the folder ("No such file or directory"), naming the file, as `open` does
        Err(e) => Err(errors::file(py, path, &e)),
    }
}

/// Hands `run` to `sink` as the run would have, each event with the tick it was raised in,
/// flushed every 100 ticks (`FlushPolicy::default()`'s count, never by wall time, so the files
/// do not depend on how fast this goes), and finishes it.
fn write_run<S: RunSink>(sink: S, run: &Run, event_ticks: &[u64]) -> Result<(), LogError> {
    let mut rec = Recorder::new(sink, FlushPolicy::default());
    let mut e = 0;
    for (k, tick) in run.ticks.iter().enumerate() {
        let from = e;
        while e < run.events.len() && event_ticks[e] <= k as u64 {
            e += 1;
        }
        rec.record(tick, &run.events[from..e])?;
    }
    rec.finish().map(|_| ())
}

#[pymethods]
impl Log {
    /// Write the log as CSV, as `armctl run` does: `ticks` gets one row per tick (`tick`,
    /// `t [s]`, `t_meas [s]`, `state`, `switched`, then per quantity and joint `q_meas_0 [rad]`,
    /// `qd_meas_0 [rad/s]`, `q_plan`, `qd_plan`, `qdd_plan [rad/s^2]`, `e_pos`, `e_int`,
    /// `tau_cmd [N*m]`, `sat [1]`; m, m/s, N for a prismatic joint), every number in the shortest
    /// form that reads back to the same float; `events` one row per event (`t [s]`, `tick`,
    /// `kind`, `move`, `joint`, the other fields as JSON). `numpy.loadtxt(ticks, delimiter=",",
    /// skiprows=1)` reads the ticks. The true plant state (`link_position`, ...) is not written:
    /// a log from hardware has the same columns.
    ///
    /// The files are created or truncated; their folder must exist. Raises `FileError` (an
    /// `OSError`) naming the path that could not be written.
    fn write_csv(&self, py: Python<'_>, ticks: PathBuf, events: PathBuf) -> PyResult<()> {
        folder_of(py, &ticks)?;
        folder_of(py, &events)?;
        let r = py.detach(|| {
            catch(|| {
                CsvSink::create(&ticks, &events, &self.header)
                    .and_then(|s| write_run(s, &self.run, &self.event_ticks))
            })
        });
        r?.map_err(|e| errors::log(py, e))
    }

    /// Write the log as an MCAP file, as `armctl run` does: JSON-schema channels `/joint_state`
    /// (measured positions rad, velocities rad/s), `/setpoint` (planned position, velocity,
    /// acceleration; the state), `/tracking_error` (rad), `/command` (N·m, saturation) with one
    /// message per tick each, log time = the tick's time in ns, `/events` one message per event,
    /// and the metadata record `armctl.run` (the arm, its joints, the period `dt` in s, and the
    /// scenario's name, file and seed for a log of `run_scenario`). For Foxglove's 3-D panel it
    /// also holds the arm: its URDF (the file it was read from, as given, or one written for a
    /// built-in arm; the attachment `robot_description.urdf` and one message on
    /// `/robot_description`, `{"data": urdf}`) and, every 10th tick, the link poses on `/tf`
    /// (`foxglove.FrameTransforms`, each link in its parent, m and x-y-z-w quaternions, at the
    /// true link positions: the URDF's links under `world`, or `world` → `base` → `link_0` … →
    /// `flange` for a built-in arm). It opens in Foxglove,
    /// PlotJuggler and the `mcap` package's reader.
    ///
    /// The file is created or truncated; its folder must exist. Raises `FileError` (an
    /// `OSError`) naming the path that could not be written.
    fn write_mcap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        folder_of(py, &path)?;
        let r = py.detach(|| {
            catch(|| {
                McapSink::create(&path, &self.header)
                    .and_then(|s| write_run(s, &self.run, &self.event_ticks))
            })
        });
        r?.map_err(|e| errors::log(py, e))
    }
}

/// Run the scenario file at `path` as `armctl run path --out out --no-figures` does, and return
/// its `Log` (s, rad, rad/s, N·m).
///
/// The file is read and checked by the command line's own reader (every key, every move;
/// examples/scenarios/*.toml), the plant, controller, moves and timed plant changes built from
/// it, and the run goes through the same loop until the scenario's `[run]` says it stops.
/// With `out` (a folder, made if missing), the run's log is written there as it runs, the same
/// files `armctl run` writes, byte for byte: `ticks.csv`, `events.csv`, `run.mcap` (see
/// `Log.write_csv`, `Log.write_mcap`). With `out=None` nothing is written. No figures are drawn
/// (`armctl.plot(log)` draws them).
///
/// Raises `FileError` (an `OSError`) for a scenario file that cannot be read or a log that
/// cannot be written, naming the path; `ScenarioError` for a refused scenario, its message the
/// one `armctl run` prints (`file:line:column: kind: key: reason`); the plant's, controller's
/// or planner's own error (`SimError`, `ControlError`, `PlanError`) for a run that stopped
/// partway (the files then hold the ticks up to there, as `armctl run` leaves them).
#[pyfunction]
#[pyo3(signature = (path, out=None))]
fn run_scenario(py: Python<'_>, path: PathBuf, out: Option<PathBuf>) -> PyResult<Log> {
    // read here (not `Scenario::load`) to keep the system's error number for FileError
    let src = std::fs::read_to_string(&path).map_err(|e| errors::file(py, &path, &e))?;
    let sc = Scenario::parse(&src, &path).map_err(|e| errors::scenario(py, e))?;
    let mut plant = sc.plant().map_err(|e| errors::sim(py, e))?;
    let mut controller = sc.controller().map_err(|e| errors::control(py, e))?;
    // written by a thread of its own as the run goes, flushed as `armctl run` flushes
    let mut recorder = match &out {
        Some(dir) => Some(
            sc.log_sinks(dir)
                .and_then(|s| BackgroundRecorder::new(s, FlushPolicy::default()))
                .map_err(|e| errors::log(py, e))?,
        ),
        None => None,
    };
    let moves = sc.loop_moves();
    let mut ticks =
        Vec::with_capacity((sc.options.max_duration / sc.plant_config.dt).min(1e6) as usize);
    let mut event_ticks = Vec::new();
    let mut log_error: Option<LogError> = None;
    let (result, finished) = py.detach(|| {
        let result = catch(|| {
            run_scheduled(
                &mut plant,
                &mut controller,
                &moves,
                &sc.changes,
                &sc.options,
                |tick, events| {
                    if let Some(rec) = recorder.as_mut() {
                        rec.record(tick, events).map_err(|e| {
                            let reason = e.to_string();
                            log_error = Some(e);
                            reason
                        })?;
                    }
                    event_ticks.extend(std::iter::repeat_n(ticks.len() as u64, events.len()));
                    ticks.push(*tick);
                    Ok(())
                },
            )
        });
        // the files end on a whole record whatever stopped the run
        let finished = recorder.take().map(|r| r.finish());
        (result, finished)
    });
    let events = match result? {
        Ok(events) => events,
        Err(_) if log_error.is_some() => {
            return Err(errors::log(py, log_error.take().expect("checked")))
        }
        Err(e) => return Err(experiment_err(py, e)),
    };
    if let Some(Err(e)) = finished {
        return Err(errors::log(py, e));
    }
    let run = Run {
        dof: sc.arm.dof(),
        ticks,
        events,
    };
    Log::new(
        py,
        run,
        sc.plant_config.sensors.side,
        sc.log_header(),
        Some(event_ticks),
    )
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    Ok(())
}
