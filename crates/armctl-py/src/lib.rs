//! Python bindings of armctl (module `armctl._native`). Thin: parse, call the core, present.

use pyo3::prelude::*;

mod arm;
mod dynamics;
mod plan;
mod sim;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    plan::register(m)?;
    arm::register(m)?;
    sim::register(m)?;
    Ok(())
}
