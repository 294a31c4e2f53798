//! Python bindings of armctl (module `armctl._native`). Thin: parse, call the core, present.
//!
//! One way everywhere: every number comes in through [`convert`] (lists, tuples, any real numpy
//! array, strided or not, lengths checked against the arm, errors naming the argument and the
//! joint), every core error goes out through [`errors`] (one tree under `armctl.Error`, a
//! `ValueError`; a file that cannot be read or written is a `FileError`, also an `OSError`), and
//! every numeric result is a numpy array.

use pyo3::prelude::*;

mod arm;
mod control;
mod convert;
mod dynamics;
mod errors;
mod mjcf;
mod plan;
mod plan_jerk;
mod results;
mod runlog;
mod sim;
mod sweep;
mod waypoints;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    plan::register(m)?;
    waypoints::register(m)?;
    arm::register(m)?;
    sim::register(m)?;
    control::register(m)?;
    mjcf::register(m)?;
    sweep::register(m)?;
    runlog::register(m)?;
    Ok(())
}
