//! Run logs from Python: `Log.write_csv` and `Log.write_mcap` write a `Log` with the core's
//! sinks (the files `armctl run` writes).

use crate::control::Log;
use crate::errors::{self, catch};
use armctl::experiment::Run;
use armctl::log::{CsvSink, FlushPolicy, LogError, McapSink, Recorder, RunSink};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A file is written only into a folder that exists (as Python's `open`): a mistyped folder is
/// an error naming the path, not a new tree of folders.
fn folder_of(py: Python<'_>, path: &Path) -> PyResult<()> {
    let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) else { return Ok(()) };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(errors::file(py, path, &std::io::Error::other(format!("{} is not a folder", dir.display())))),
        // the system's error for the folder ("No such file or directory"), naming the file, as `open` does
        Err(e) => Err(errors::file(py, path, &e)),
    }
}

/// Hands `run` to `sink` as the run would have, each event with the tick it was raised in,
/// flushed every 100 ticks (`FlushPolicy::default()`'s count, never by wall time, so the files
/// do not depend on how fast this goes), and finishes it.
fn write_run<S: RunSink>(sink: S, run: &Run, event_ticks: &[u64]) -> Result<(), LogError> {
    let mut rec = Recorder::new(sink, FlushPolicy { wall: Duration::MAX, ..FlushPolicy::default() });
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
        let r = py.detach(|| catch(|| CsvSink::create(&ticks, &events, &self.header).and_then(|s| write_run(s, &self.run, &self.event_ticks))));
        r?.map_err(|e| errors::log(py, e))
    }

    /// Write the log as an MCAP file, as `armctl run` does: JSON-schema channels `/joint_state`
    /// (measured positions rad, velocities rad/s), `/setpoint` (planned position, velocity,
    /// acceleration; the state), `/tracking_error` (rad), `/command` (N·m, saturation) with one
    /// message per tick each, log time = the tick's time in ns, `/events` one message per event,
    /// and the metadata record `armctl.run` (the arm, its joints, the period `dt` in s). It
    /// opens in Foxglove,
    /// PlotJuggler and the `mcap` package's reader.
    ///
    /// The file is created or truncated; its folder must exist. Raises `FileError` (an
    /// `OSError`) naming the path that could not be written.
    fn write_mcap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        folder_of(py, &path)?;
        let r = py.detach(|| catch(|| McapSink::create(&path, &self.header).and_then(|s| write_run(s, &self.run, &self.event_ticks))));
        r?.map_err(|e| errors::log(py, e))
    }
}
