//! `armctl demo`: the paper's experiment (chapter 7, "Results", and Appendix A) on the simulated
//! VIC-ARM, printed as a short report and drawn as the twelve figures of Appendix A and one
//! overview.
//!
//! Joints 0, 1 and 2 move 10° each from q = (0, 0.3, −0.4, 0, 0, 0) rad. The arm carries 2 kg
//! at its flange — over four times the pound it is rated for — and the controller is not told:
//! it plans with the nominal model, as the paper's did. The plant has the paper's 20 %
//! tachometer noise, stiction, backlash, current limits and back-EMF. The servo and the
//! supervisor run at their defaults, with the paper's 20 ms of replanning latency, during which
//! the arm hovers at the velocities it had.
//!
//! The experiment is the shipped scenario `examples/scenarios/paper.toml`, built into the binary:
//! `armctl run` of that file is the same run, and the demo writes the same log (ticks.csv,
//! events.csv, run.mcap) beside its figures.
//!
//! The replanned trajectories of Figures 9–12 are rebuilt from the run's log and events (the
//! hover's state and the eased limits the replan event reports) with the same planner call the
//! supervisor made; the figures overlay them on the reference the controller really followed.

use crate::figures::View;
use crate::plot::{self, Figure, Marker, Panel, Series, Style, GREY};
use crate::scenario::Scenario;
use armctl::control::{ControlState, Estimate, EventKind};
use armctl::experiment::metrics::{evaluate, Outcome, Tolerance};
use armctl::experiment::{run_scheduled, Run};
use armctl::log::{BackgroundRecorder, CsvSink, FlushPolicy, LogHeader, McapSink};
use armctl::plan::{self, plan_any_dof, AnyDofProblem, AnyDofTrajectory, Profile};
use std::path::Path;

/// The shipped scenario the demo runs: `examples/scenarios/paper.toml`, built in so the demo
/// needs no file (and `armctl run examples/scenarios/paper.toml` gives the same run).
pub const SCENARIO: &str = include_str!("../../../examples/scenarios/paper.toml");
/// Where the built-in scenario is said to come from in messages and the log's header.
const SCENARIO_PATH: &str = "examples/scenarios/paper.toml";
/// The VIC-ARM's rated load: about one pound, kg.
const RATED_KG: f64 = 0.45;

/// The demo's scenario, checked.
pub fn scenario() -> Result<Scenario, String> {
    Scenario::parse(SCENARIO, Path::new(SCENARIO_PATH))
        .map_err(|e| format!("the built-in scenario: {e}"))
}

/// The demo's scenario and its run.
pub struct Demo {
    pub scenario: Scenario,
    pub run: Run,
    pub outcome: Outcome,
    /// The move as first planned (the paper's "constant-time trajectories").
    pub initial: AnyDofTrajectory,
    /// The limits the move started with: velocity (rad/s) and acceleration (rad/s²).
    pub limits: (Vec<f64>, Vec<f64>),
}

/// A replan, as the log and the events tell it.
pub struct Replan {
    /// When the alarm came, s.
    pub time: f64,
    /// When the new plan took over (after the hover), s.
    pub start: f64,
    /// The state it was planned from: position (rad) and velocity (rad/s).
    pub from: (Vec<f64>, Vec<f64>),
    /// The eased limits: velocity (rad/s) and acceleration (rad/s²).
    pub limits: (Vec<f64>, Vec<f64>),
    /// The new plan, rebuilt.
    pub plan: AnyDofTrajectory,
}

/// Run the paper's experiment; with `log_dir`, write its log there as it runs (ticks.csv,
/// events.csv and run.mcap, what `armctl run` writes).
pub fn experiment(log_dir: Option<&Path>) -> Result<Demo, String> {
    let sc = scenario()?;
    let [mv] = &sc.moves[..] else {
        return Err("the built-in scenario must have one move".into());
    };
    let target = mv.motion.position.clone();
    let mut plant = sc.plant().map_err(|e| e.to_string())?;
    let mut ctl = sc.controller().map_err(|e| e.to_string())?;
    let dt = sc.plant_config.dt;
    let mut recorder = match log_dir {
        Some(dir) => {
            let header = LogHeader::new(&sc.arm, dt)
                .with("scenario", &sc.name)
                .with("scenario_file", SCENARIO_PATH)
                .with("seed", &sc.seed.to_string());
            let csv = CsvSink::create(dir.join("ticks.csv"), dir.join("events.csv"), &header)
                .map_err(|e| format!("log: {e}"))?;
            let mcap =
                McapSink::create(dir.join("run.mcap"), &header).map_err(|e| format!("log: {e}"))?;
            Some(
                BackgroundRecorder::new((csv, mcap), FlushPolicy::default())
                    .map_err(|e| format!("log: {e}"))?,
            )
        }
        None => None,
    };
    let mut ticks = Vec::with_capacity((sc.options.max_duration / dt) as usize + 1);
    let events = run_scheduled(
        &mut plant,
        &mut ctl,
        &sc.loop_moves(),
        &sc.changes,
        &sc.options,
        |tick, events| {
            if let Some(r) = recorder.as_mut() {
                r.record(tick, events).map_err(|e| format!("log: {e}"))?;
            }
            ticks.push(*tick);
            Ok(())
        },
    )
    .map_err(|e| e.to_string())?;
    if let Some(r) = recorder {
        r.finish().map_err(|e| format!("log: {e}"))?;
    }
    let run = Run {
        dof: sc.arm.dof(),
        ticks,
        events,
    };
    let outcome = evaluate(
        &run,
        &sc.start,
        &target,
        sc.plant_config.sensors.side,
        &Tolerance::default(),
    );
    // the first plan, as the controller made it: from where its first reading put the arm
    let first = run.ticks.first().ok_or("empty run")?;
    let mut probe = sc.controller().map_err(|e| e.to_string())?;
    let n = sc.arm.dof();
    let m = armctl::signals::Measurement::new(
        0.0,
        &first.measured_position[..n],
        &first.measured_velocity[..n],
    )
    .map_err(|e| e.to_string())?;
    probe.update(0.0, &m).map_err(|e| e.to_string())?;
    // the paper's scheme plans second order
    let initial = *probe
        .move_to(&target, None)
        .map_err(|e| e.to_string())?
        .trajectory
        .second()
        .ok_or("the demo's plan is not second order")?;
    let limits = (
        probe.max_velocity().to_vec(),
        probe.max_acceleration().to_vec(),
    );
    Ok(Demo {
        scenario: sc,
        run,
        outcome,
        initial,
        limits,
    })
}

impl Demo {
    /// Where the arm starts, rad.
    pub fn start(&self) -> &[f64] {
        &self.scenario.start
    }

    /// The move's target, rad.
    pub fn target(&self) -> &[f64] {
        &self.scenario.moves[0].motion.position
    }

    /// The replanning latency (the hover), s.
    pub fn latency(&self) -> f64 {
        self.scenario.controller.supervisor.replan_latency
    }

    /// The payload the controller is not told of, kg.
    pub fn payload_kg(&self) -> f64 {
        self.scenario.payload.map_or(0.0, |p| p.mass)
    }

    /// Ticks from time `t` (s): the index of the first tick at or after it.
    fn tick_at(&self, t: f64) -> usize {
        self.run
            .ticks
            .iter()
            .position(|k| k.time >= t - 1e-9)
            .unwrap_or(self.run.ticks.len() - 1)
    }

    /// Every replan, rebuilt from the log and the events.
    pub fn replans(&self) -> Result<Vec<Replan>, String> {
        let mut out = Vec::new();
        for e in &self.run.events {
            let EventKind::Replan {
                max_velocity,
                max_acceleration,
                ..
            } = e.kind
            else {
                continue;
            };
            // the hover's reference at its first tick is the state the plan was made from
            let k = self.tick_at(e.time);
            let r = &self.run.ticks[k].reference;
            let p: Vec<f64> = (0..6)
                .map(|j| r[j].position + r[j].velocity * self.latency())
                .collect();
            let v: Vec<f64> = (0..6).map(|j| r[j].velocity).collect();
            let mut pr = AnyDofProblem::new(6);
            pr.position[..6].copy_from_slice(&p);
            pr.velocity[..6].copy_from_slice(&v);
            pr.target_position[..6].copy_from_slice(self.target());
            pr.max_velocity[..6].copy_from_slice(&max_velocity[..6]);
            pr.max_acceleration[..6].copy_from_slice(&max_acceleration[..6]);
            for (j, jm) in self.scenario.arm.joints().iter().enumerate() {
                pr.min_position[j] = jm.min_position;
                pr.max_position[j] = jm.max_position;
            }
            let mut options = self.scenario.controller.plan;
            options.forbid_overspeed = self.scenario.controller.supervisor.forbid_overspeed;
            let plan = plan_any_dof(&pr, &options).map_err(|e| e.to_string())?;
            out.push(Replan {
                time: e.time,
                start: e.time + self.latency(),
                from: (p, v),
                limits: (max_velocity[..6].to_vec(), max_acceleration[..6].to_vec()),
                plan,
            });
        }
        Ok(out)
    }
}

/// Minimum-time profiles of joints `joints` from `from` (rad, rad/s) to the target at rest with
/// `limits` (rad/s, rad/s²): step one.
fn minimum_time(
    t: &[f64],
    from: &(Vec<f64>, Vec<f64>),
    limits: &(Vec<f64>, Vec<f64>),
) -> Result<Vec<Profile>, String> {
    (0..3)
        .map(|j| {
            plan::min_time_profile(from.0[j], from.1[j], t[j], 0.0, limits.0[j], limits.1[j])
                .map_err(|e| e.to_string())
        })
        .collect()
}

fn sample(
    p: &Profile,
    t0: f64,
    until: f64,
    f: impl Fn(&plan::JointState) -> f64,
) -> Vec<(f64, f64)> {
    let n = ((until - t0) / 1e-3).ceil().max(1.0) as usize;
    (0..=n)
        .map(|k| {
            let t = (t0 + k as f64 * 1e-3).min(until);
            (t, f(&p.at(t - t0)))
        })
        .collect()
}

impl Demo {
    /// The run as the shared figures see it.
    fn view(&self) -> View<'_> {
        View {
            ticks: &self.run.ticks,
            events: &self.run.events,
            latency: self.latency(),
        }
    }
}

fn time_panel(d: &Demo, title: &str, y_label: &str) -> Panel {
    d.view().time_panel(title, y_label)
}

fn single(title: &str, panel: Panel) -> Figure {
    Figure {
        title: title.into(),
        panels: vec![panel],
        columns: 1,
    }
}

/// The twelve figures of Appendix A and the overview, as (file stem, figure).
pub fn figures(d: &Demo) -> Result<Vec<(String, Figure)>, String> {
    let ticks = &d.run.ticks;
    let end = ticks.last().map_or(1.0, |t| t.time);
    let replans = d.replans()?;
    let mut out = Vec::new();
    let names = ["Zero", "One"];
    let view = d.view();
    let noise = d.scenario.plant_config.sensors.velocity_noise;
    for j in 0..2 {
        // Figures 1–2: actual velocity
        let fig = view.velocity(
            j,
            &format!(
                "Figure {}: velocity of joint {}",
                j + 1,
                names[j].to_lowercase()
            ),
            &format!("Velocity of Joint {}", names[j]),
            noise,
        );
        out.push((format!("fig{:02}_velocity_joint{j}", j + 1), fig));
    }
    for j in 0..2 {
        // Figures 3–4: cumulative (integrated) error
        let fig = view.cumulative_error(
            j,
            &format!(
                "Figure {}: cumulative error of joint {}",
                j + 3,
                names[j].to_lowercase()
            ),
            &format!("Cumulative Error of Joint {}", names[j]),
        );
        out.push((format!("fig{:02}_cumulative_error_joint{j}", j + 3), fig));
    }
    let start_state = (d.start().to_vec(), vec![0.0; d.start().len()]);
    let minimum = minimum_time(d.target(), &start_state, &d.limits)?;
    let t0_move = ticks
        .iter()
        .find(|t| t.state == ControlState::Moving)
        .map_or(0.0, |t| t.time);
    for j in 0..2 {
        // Figures 5–6: each joint's own minimum-time trajectory
        let m = &minimum[j];
        let mut p = Panel::new(
            format!(
                "Figure {}: minimum-time trajectory for joint {} alone ({:.3} s)",
                j + 5,
                names[j].to_lowercase(),
                m.duration()
            ),
            "time (s)",
            "velocity (rad/s)",
        );
        p.series.push(Series::new(
            "minimum-time velocity (step one)",
            sample(m, t0_move, t0_move + m.duration(), |s| s.velocity),
            Style::Line,
            j,
        ));
        p.vlines.push(Marker {
            at: t0_move + d.initial.duration(),
            label: format!("slowest joint's time {:.3} s", d.initial.duration()),
            colour: GREY,
        });
        p.x_range = Some((0.0, t0_move + d.initial.duration() * 1.05));
        out.push((
            format!("fig{:02}_minimum_time_joint{j}", j + 5),
            single(
                &format!("Minimum Time Trajectory for Joint {}", names[j]),
                p,
            ),
        ));
    }
    for j in 0..2 {
        // Figures 7–8: the initial constant-time trajectory, and what the arm did
        let prof = d
            .initial
            .profile(j)
            .ok_or("the initial plan has too few joints")?;
        let mut p = time_panel(
            d,
            &format!(
                "Figure {}: initial constant-time trajectory for joint {}",
                j + 7,
                names[j].to_lowercase()
            ),
            "velocity (rad/s)",
        );
        p.series.push(Series::new(
            format!("first plan (time-to-go {:.3} s)", d.initial.duration()),
            sample(prof, t0_move, t0_move + prof.duration(), |s| s.velocity),
            Style::Dashed,
            1,
        ));
        p.series.push(Series::new(
            "true drive-shaft velocity",
            ticks
                .iter()
                .map(|t| (t.time, t.motor_velocity[j]))
                .collect(),
            Style::Line,
            0,
        ));
        out.push((
            format!("fig{:02}_initial_trajectory_joint{j}", j + 7),
            single(&format!("Actual Trajectory for Joint {}", names[j]), p),
        ));
    }
    for j in 0..2 {
        // Figures 9–10: minimum-time trajectories from where the arm was at each replan
        let mut p = time_panel(
            d,
            &format!(
                "Figure {}: minimum-time trajectories for joint {} at each replan (eased limits)",
                j + 9,
                names[j].to_lowercase()
            ),
            "velocity (rad/s)",
        );
        for (k, r) in replans.iter().enumerate() {
            let m = minimum_time(d.target(), &r.from, &r.limits)?;
            p.series.push(Series::new(
                format!(
                    "replan {} at {:.0} ms: {:.3} s",
                    k + 1,
                    1e3 * r.time,
                    m[j].duration()
                ),
                sample(&m[j], r.start, r.start + m[j].duration(), |s| s.velocity),
                Style::Line,
                k,
            ));
        }
        out.push((
            format!("fig{:02}_replanned_minimum_time_joint{j}", j + 9),
            single(
                &format!("Minimum Time Trajectory for Joint {}", names[j]),
                p,
            ),
        ));
    }
    for j in 0..2 {
        // Figures 11–12: the current trajectory after each replan, the last one final
        let mut p = time_panel(
            d,
            &format!(
                "Figure {}: trajectories after replanning for joint {} (the last one final)",
                j + 11,
                names[j].to_lowercase()
            ),
            "velocity (rad/s)",
        );
        let first = d
            .initial
            .profile(j)
            .ok_or("the initial plan has too few joints")?;
        p.series.push(Series::new(
            "first plan",
            sample(first, t0_move, t0_move + first.duration(), |s| s.velocity),
            Style::Dashed,
            GREY,
        ));
        for (k, r) in replans.iter().enumerate() {
            let prof = r.plan.profile(j).ok_or("a replan has too few joints")?;
            let label = if k + 1 == replans.len() {
                format!("final plan ({:.3} s to go)", r.plan.duration())
            } else {
                format!("replan {} ({:.3} s to go)", k + 1, r.plan.duration())
            };
            p.series.push(Series::new(
                label,
                sample(prof, r.start, r.start + prof.duration(), |s| s.velocity),
                Style::Dashed,
                k,
            ));
        }
        p.series.push(Series::new(
            "true drive-shaft velocity",
            ticks
                .iter()
                .map(|t| (t.time, t.motor_velocity[j]))
                .collect(),
            Style::Line,
            0,
        ));
        out.push((
            format!("fig{:02}_current_trajectory_joint{j}", j + 11),
            single(&format!("Current Trajectory for Joint {}", names[j]), p),
        ));
    }
    let title = format!(
        "The paper's experiment: VIC-ARM with {} kg it was not told of ({:.1}× its rating), 20 % velocity noise; every joint home at {:.3} s",
        d.payload_kg(),
        d.payload_kg() / RATED_KG,
        d.outcome.completion_time.unwrap_or(end)
    );
    out.push((
        "overview".into(),
        view.overview(title, &d.scenario.arm, &[0, 1, 2]),
    ));
    Ok(out)
}

/// The report the demo prints.
pub fn report(d: &Demo) -> Result<String, String> {
    use std::fmt::Write as _;
    let mut s = String::new();
    let w = |s: &mut String, line: String| {
        let _ = writeln!(s, "{line}");
    };
    let dt = d.scenario.controller.dt;
    w(&mut s, "armctl demo — the paper's experiment (Blanchard 1976, Results and Appendix A) on the simulated VIC-ARM".into());
    w(
        &mut s,
        format!(
            "  scenario {SCENARIO_PATH} (built in), seed {}",
            d.scenario.seed
        ),
    );
    w(
        &mut s,
        format!("  joints 0–2 move 10° each from q = {:?} rad", d.start()),
    );
    w(&mut s, format!("  payload {} kg at the flange, {:.1}× the arm's rated {RATED_KG} kg; the controller is not told of it", d.payload_kg(), d.payload_kg() / RATED_KG));
    w(
        &mut s,
        "  plant: 20 % tachometer noise, stiction, 0.3° backlash, current limits and back-EMF"
            .into(),
    );
    w(&mut s, format!("  controller: defaults (servo at {:.0} Hz, supervisor on); replanning latency {:.0} ms, the arm hovering meanwhile", 1.0 / dt, 1e3 * d.latency()));
    w(&mut s, String::new());
    let md = d.initial.min_durations();
    w(
        &mut s,
        format!(
            "step one — minimum time of each joint alone: {} s",
            md[..3]
                .iter()
                .map(|t| format!("{t:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    w(
        &mut s,
        format!(
            "step two — common time-to-go {:.3} s, the slowest joint's",
            d.initial.duration()
        ),
    );
    w(&mut s, format!("  limits: velocity {} rad/s, acceleration {} rad/s² (from the nominal model's torque margin)", fmt3(&d.limits.0[..3]), fmt3(&d.limits.1[..3])));
    let replans = d.replans()?;
    let mut k_replan = 0;
    for e in &d.run.events {
        match e.kind {
            EventKind::Alarm {
                joint,
                integrated_error,
                limit,
                early,
                drive_saturated,
                estimate,
                estimate_used,
                eased,
                ..
            } => {
                let tick = (e.time / dt).round() as u64;
                w(&mut s, String::new());
                w(&mut s, format!(
                    "alarm at {:.0} ms (tick {tick}, {} of the paper's double intervals; the paper's joint one passed its limit after 68): joint {joint}, integrated error {:.2} mrad{}",
                    1e3 * e.time,
                    tick / 2,
                    1e3 * integrated_error,
                    if early { format!(" (limit {:.0} mrad; its drive was saturated and short of the plan)", 1e3 * limit) } else { format!(" > limit {:.0} mrad", 1e3 * limit) }
                ));
                match estimate {
                    Estimate::Slope(a) => w(&mut s, format!(
                        "  slope it managed {a:.3} rad/s²{}; limit eased 20 % to {eased:.3} rad/s²",
                        match (estimate_used, drive_saturated) {
                            (true, _) => ", all its saturated drive could do",
                            (false, true) => " (too few ticks since its error was least to trust the fit: the limit in force is eased)",
                            (false, false) => " (its drive had more to give: the limit in force is eased)",
                        }
                    )),
                    Estimate::Speed(v) => w(&mut s, format!("  speed it kept {v:.3} rad/s, eased 20 % to {eased:.3} rad/s")),
                    Estimate::TimeScale(k) => w(&mut s, format!("  the rest of its plan slowed {k:.3}× in time to fit its torque limit: acceleration limit {eased:.3} rad/s²")),
                }
            }
            EventKind::Replan {
                old_time_to_go,
                new_time_to_go,
                relaxed,
                final_velocity,
                ..
            } => {
                let r = &replans[k_replan];
                k_replan += 1;
                w(
                    &mut s,
                    format!(
                        "  hover {:.0} ms at {} rad/s, then every joint replanned from there",
                        1e3 * d.latency(),
                        fmt3(&r.from.1[..3])
                    ),
                );
                let rel: Vec<String> = (0..6)
                    .filter(|&j| relaxed[j])
                    .map(|j| format!("joint {j} → {:.3} rad/s", final_velocity[j]))
                    .collect();
                w(&mut s, format!(
                    "  time-to-go {old_time_to_go:.3} → {new_time_to_go:.3} s; final velocities {}",
                    if rel.is_empty() { "kept".to_string() } else { format!("relaxed: {}", rel.join(", ")) }
                ));
            }
            EventKind::Fault { reason } => w(&mut s, format!("fault at {:.3} s: {reason}", e.time)),
            _ => {}
        }
    }
    w(&mut s, String::new());
    let o = &d.outcome;
    let last = d.run.ticks.last().ok_or("empty run")?;
    let t = d.target();
    for j in 0..3 {
        w(&mut s, format!(
            "joint {j}: home at {} — drive shaft {:+.3} mrad from target, link {:+.3} mrad (it rests in its backlash)",
            o.settle_time[j].map_or("never".into(), |x| format!("{x:.3} s")),
            1e3 * (last.motor_position[j] - t[j]),
            1e3 * (last.link_position[j] - t[j])
        ));
    }
    w(&mut s, format!(
        "all joints within 1 mrad and 0.01 rad/s: {}; the moving joints arrived within {} of one another",
        o.completion_time.map_or("never".into(), |x| format!("at {x:.3} s")),
        o.arrival_spread.map_or("—".into(), |x| format!("{:.0} ms", 1e3 * x))
    ));
    w(
        &mut s,
        format!(
            "largest command step at a switch {:.2} N·m, in ordinary ticks {:.2} N·m",
            o.largest_switch_step, o.largest_ordinary_step
        ),
    );
    Ok(s)
}

fn fmt3(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// `armctl demo`: run, print, draw.
pub fn run_demo(out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let d = experiment(Some(out))?;
    print!("{}", report(&d)?);
    let figs = figures(&d)?;
    for (stem, fig) in &figs {
        plot::write(&out.join(stem), fig)?;
    }
    println!(
        "\nwrote {} figures (PNG and SVG) into {}",
        figs.len(),
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The replans the figures draw, rebuilt from the log and the events, are the plans the
    /// controller followed: sampled at every tick from their start until the next replan, they
    /// give the logged reference to 1e-9 (catches a rebuild from the wrong state, with the wrong
    /// limits or without the hover's latency).
    #[test]
    fn the_rebuilt_replans_are_the_plans_followed() {
        let d = experiment(None).unwrap();
        let replans = d.replans().unwrap();
        assert!(!replans.is_empty());
        for (k, r) in replans.iter().enumerate() {
            let until = replans.get(k + 1).map_or(f64::INFINITY, |n| n.time);
            let mut checked = 0;
            for t in d.run.ticks.iter().filter(|t| {
                t.time >= r.start - 1e-9 && t.time < until - 1e-9 && t.state == ControlState::Moving
            }) {
                let s = r.plan.at(t.time - r.start);
                for j in 0..6 {
                    assert!(
                        (s[j].position - t.reference[j].position).abs() < 1e-9,
                        "replan {k}, joint {j}, t {}",
                        t.time
                    );
                    assert!((s[j].velocity - t.reference[j].velocity).abs() < 1e-9);
                }
                checked += 1;
            }
            assert!(checked > 50, "{checked}");
        }
        // and the first plan is what the controller followed until the first alarm (it started
        // at the first tick after the call, 1 ms)
        let first = &replans[0];
        let mut checked = 0;
        for t in d
            .run
            .ticks
            .iter()
            .filter(|t| t.state == ControlState::Moving && t.time < first.time - 1e-9)
        {
            let s = d.initial.at(t.time - 1e-3);
            for j in 0..6 {
                assert!(
                    (s[j].position - t.reference[j].position).abs() < 1e-9,
                    "joint {j}, t {}",
                    t.time
                );
            }
            checked += 1;
        }
        assert!(checked > 30);
    }

    /// The report says what the run did: the alarm, the hover, the replan, every joint's arrival
    /// (catches a report that reads the first plan only, or misses the events).
    #[test]
    fn the_report_tells_the_run() {
        let d = experiment(None).unwrap();
        let r = report(&d).unwrap();
        assert!(r.contains("alarm at"), "{r}");
        assert!(r.contains("hover 20 ms"), "{r}");
        assert!(r.contains("time-to-go 0.540 s"), "{r}");
        for j in 0..3 {
            assert!(r.contains(&format!("joint {j}: home at")), "{r}");
        }
        assert!(d.outcome.completed);
        assert_eq!(figures(&d).unwrap().len(), 13);
    }
}
