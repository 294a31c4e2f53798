//! The benchmark grid from Python, one point at a time: `sweep_plan` checks a grid and lists its
//! points (each a tuple of plain, picklable values), `sweep_point` runs one. `armctl.sweep`
//! (python/armctl/sweep.py) hands the points to any `concurrent.futures.Executor`.
//!
//! The same core calls as `armctl sweep`: the move sets from `standard_move_sets`, the points in
//! `grid_points`' order, each run by `run_point` with the seed hashed from its coordinates, the
//! rows written by `csv_line`. A point is a pure function of its arguments, so the rows do not
//! depend on which process or machine ran it.

use crate::errors::{self, catch, Domain};
use armctl::experiment::compare::{
    benchmark_arm, csv_line, grid_points, run_point, standard_move_sets, Contender, GridPoint,
    Medium, Row, CSV_HEADER,
};
use armctl::experiment::{ExperimentError, Move};
use pyo3::create_exception;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    armctl,
    SweepError,
    errors::Error,
    "A benchmark grid was refused: `.setting` names the grid's setting at fault (\"arm\", \
     \"start\", \"sets\", \"payloads\", \"media\", \"noise\", \"controllers\", \"seed\")."
);

fn bad(py: Python<'_>, setting: &str, msg: impl Into<String>) -> PyErr {
    let e = SweepError::new_err(msg.into());
    let v = e.value(py);
    let _ = v.setattr("joint", py.None());
    let _ = v.setattr("setting", setting);
    e
}

fn experiment_err(py: Python<'_>, e: ExperimentError) -> PyErr {
    match e {
        ExperimentError::Sim(s) => errors::sim(py, s),
        ExperimentError::Control(c) => errors::control(py, c),
        ExperimentError::Model(m) => errors::model(py, m),
        ExperimentError::Dynamics(d) => errors::dynamics(py, d),
        e => Domain::Control.err(py, None, e.to_string()),
    }
}

fn arm(py: Python<'_>, name: &str) -> PyResult<armctl::arm::ArmModel> {
    benchmark_arm(name).ok_or_else(|| {
        bad(
            py,
            "arm",
            format!("arm: unknown arm {name:?}: vicarm, puma560 or stanford"),
        )
    })
}

fn contenders(py: Python<'_>, codes: &[String]) -> PyResult<Vec<Contender>> {
    if codes.len() == 1 && codes[0].trim() == "all" {
        return Ok(Contender::ALL.to_vec());
    }
    codes
        .iter()
        .map(|c| {
            Contender::from_code(c).ok_or_else(|| bad(py, "controllers", format!("controllers: unknown controller {:?}: give a–g (or step, fixed, abort, oracle, adaptive, adaptive-gravity, no-overspeed), or all", c.trim())))
        })
        .collect()
}

fn medium(py: Python<'_>, name: &str) -> PyResult<Medium> {
    Medium::from_name(name).ok_or_else(|| {
        bad(
            py,
            "media",
            format!("media: unknown medium {name:?}: give air and/or water"),
        )
    })
}

fn finite_non_negative(py: Python<'_>, setting: &str, what: &str, xs: &[f64]) -> PyResult<()> {
    match xs.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        Some(x) => Err(bad(
            py,
            setting,
            format!("{setting}: {what} {x} must be finite and non-negative"),
        )),
        None => Ok(()),
    }
}

type MoveSpec = (Vec<f64>, Option<Vec<f64>>);
type Point = (
    String,
    Vec<f64>,
    Vec<Vec<MoveSpec>>,
    usize,
    f64,
    String,
    f64,
    Vec<String>,
);

/// Check a grid and list its points in the canonical order (set, medium, noise, payload): each
/// `(arm, start, move_sets, set, lambda, medium, noise, controllers)`, the arguments of
/// `sweep_point`. The move sets are drawn here, once, from `seed`.
#[pyfunction]
#[pyo3(signature = (arm, start, sets, payloads, media, noise, controllers, seed))]
#[allow(clippy::too_many_arguments)]
fn sweep_plan(
    py: Python<'_>,
    arm: String,
    start: Vec<f64>,
    sets: Vec<usize>,
    payloads: Vec<f64>,
    media: Vec<String>,
    noise: Vec<f64>,
    controllers: Vec<String>,
    seed: u64,
) -> PyResult<Vec<Point>> {
    let model = self::arm(py, &arm)?;
    if start.len() != model.dof() {
        return Err(bad(
            py,
            "start",
            format!(
                "start: {} entries, the arm has {} joints",
                start.len(),
                model.dof()
            ),
        ));
    }
    if let Some(x) = start.iter().find(|x| !x.is_finite()) {
        return Err(bad(py, "start", format!("start: {x} rad is not finite")));
    }
    if let Some(n) = sets.iter().find(|n| **n == 0) {
        return Err(bad(
            py,
            "sets",
            format!("sets: {n} moves per set: give at least one"),
        ));
    }
    finite_non_negative(py, "payloads", "payload λ =", &payloads)?;
    finite_non_negative(py, "noise", "noise", &noise)?;
    let media: Vec<Medium> = media
        .iter()
        .map(|m| medium(py, m))
        .collect::<PyResult<_>>()?;
    let _ = contenders(py, &controllers)?;
    for (setting, empty) in [
        ("sets", sets.is_empty()),
        ("payloads", payloads.is_empty()),
        ("media", media.is_empty()),
        ("noise", noise.is_empty()),
        ("controllers", controllers.is_empty()),
    ] {
        if empty {
            return Err(bad(
                py,
                setting,
                format!("{setting}: empty: give at least one"),
            ));
        }
    }
    let drawn = py
        .detach(|| catch(|| standard_move_sets(&model, &start, &sets, seed)))?
        .map_err(|e| experiment_err(py, e))?;
    let spec: Vec<Vec<MoveSpec>> = drawn
        .iter()
        .map(|set| {
            set.iter()
                .map(|m| (m.position.clone(), m.velocity.clone()))
                .collect()
        })
        .collect();
    Ok(grid_points(drawn.len(), &payloads, &media, &noise)
        .into_iter()
        .map(|p| {
            (
                arm.clone(),
                start.clone(),
                spec.clone(),
                p.set,
                p.lambda,
                p.medium.name().to_string(),
                p.noise,
                controllers.clone(),
            )
        })
        .collect())
}

fn row<'py>(py: Python<'py>, r: &Row) -> PyResult<Bound<'py, PyDict>> {
    let o = &r.outcome;
    let d = PyDict::new(py);
    let ct = o.completion_time.unwrap_or(f64::NAN);
    d.set_item("set", r.point.set)?;
    d.set_item("lambda", r.point.lambda)?;
    d.set_item("medium", r.point.medium.name())?;
    d.set_item("noise", r.point.noise)?;
    d.set_item("controller", r.contender.name())?;
    d.set_item("m_crit_kg", r.critical_mass)?;
    d.set_item("completed", o.completed)?;
    d.set_item("completion_s", ct)?;
    d.set_item("oracle_s", r.oracle_time)?;
    d.set_item("completion_over_oracle", ct / r.oracle_time)?;
    d.set_item("arrival_spread_s", o.arrival_spread.unwrap_or(f64::NAN))?;
    d.set_item("final_error_rad", o.final_error)?;
    d.set_item("final_link_error_rad", o.final_link_error)?;
    d.set_item("final_speed_rad_s", o.final_speed)?;
    d.set_item("worst_tracking_rad", o.worst_tracking_error)?;
    d.set_item("overshoot_rad", o.overshoot)?;
    d.set_item("alarms", o.alarms)?;
    d.set_item("replans", o.replans)?;
    d.set_item("switch_step_Nm", o.largest_switch_step)?;
    d.set_item("ordinary_step_Nm", o.largest_ordinary_step)?;
    Ok(d)
}

/// Run one grid point (the arguments `sweep_plan` listed): `(rows, csv_lines, skipped)`, the rows
/// as dicts keyed by the CSV's columns (full precision; NaN where the CSV says NaN), their CSV
/// lines as `armctl sweep` writes them, and `None`, or no rows and why the point was skipped.
#[pyfunction]
#[pyo3(signature = (arm, start, move_sets, set, lam, medium, noise, controllers))]
#[allow(clippy::too_many_arguments)]
fn sweep_point<'py>(
    py: Python<'py>,
    arm: String,
    start: Vec<f64>,
    move_sets: Vec<Vec<MoveSpec>>,
    set: usize,
    lam: f64,
    medium: String,
    noise: f64,
    controllers: Vec<String>,
) -> PyResult<(Bound<'py, PyList>, Vec<String>, Option<String>)> {
    let model = self::arm(py, &arm)?;
    let medium = self::medium(py, &medium)?;
    let contenders = self::contenders(py, &controllers)?;
    let sets: Vec<Vec<Move>> = move_sets
        .into_iter()
        .map(|s| {
            s.into_iter()
                .map(|(position, velocity)| Move {
                    at: 0.0,
                    position,
                    velocity,
                })
                .collect()
        })
        .collect();
    let point = GridPoint {
        set,
        lambda: lam,
        medium,
        noise,
    };
    let result = py
        .detach(|| catch(|| run_point(&model, &start, &sets, point, &contenders)))?
        .map_err(|e| experiment_err(py, e))?;
    let list = PyList::empty(py);
    match result {
        Ok(rows) => {
            for r in &rows {
                list.append(row(py, r)?)?;
            }
            Ok((list, rows.iter().map(csv_line).collect(), None))
        }
        Err(s) => Ok((list, Vec::new(), Some(s.reason))),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SweepError", m.py().get_type::<SweepError>())?;
    m.add("SWEEP_CSV_HEADER", CSV_HEADER)?;
    m.add_function(wrap_pyfunction!(sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_point, m)?)?;
    Ok(())
}
