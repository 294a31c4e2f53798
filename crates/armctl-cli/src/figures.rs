//! The figures of a closed-loop run, shared by `armctl demo` and `armctl run`: the overview
//! (positions, velocities, integrated errors, torque commands, with the alarms, hovers and
//! replans marked) and, per joint, its velocity and its cumulative (integrated) error.

use crate::plot::{Figure, Marker, Panel, Series, Style, ALARM, GREY, REPLAN};
use armctl::arm::ArmModel;
use armctl::control::{Event, EventKind, DEFAULT_ALARM_ERROR};
use armctl::experiment::Tick;

/// What the figures are drawn from: the run's ticks (all of them, or every k-th of a long run),
/// its events, and the replanning latency (s) after which a replan's new plan takes over.
pub struct View<'a> {
    pub ticks: &'a [Tick],
    pub events: &'a [Event],
    pub latency: f64,
}

impl View<'_> {
    /// The alarm limit on the integrated error the run's alarms name, rad (the default where
    /// none came).
    pub fn alarm_limit(&self) -> f64 {
        self.events
            .iter()
            .find_map(|e| match e.kind {
                EventKind::Alarm { limit, .. } => Some(limit),
                _ => None,
            })
            .unwrap_or(DEFAULT_ALARM_ERROR)
    }

    /// The joints whose plan goes more than 1 mrad (or 1 mm) from where it started: those the
    /// run moved, not those a move only held or nudged.
    pub fn moving_joints(&self, dof: usize) -> Vec<usize> {
        let Some(first) = self.ticks.first() else {
            return Vec::new();
        };
        (0..dof)
            .filter(|&j| {
                self.ticks
                    .iter()
                    .any(|t| (t.reference[j].position - first.reference[j].position).abs() > 1e-3)
            })
            .collect()
    }

    /// A panel over the run's time, its events marked.
    pub fn time_panel(&self, title: &str, y_label: &str) -> Panel {
        let mut p = Panel::new(title, "time (s)", y_label);
        p.x_range = Some((0.0, self.ticks.last().map_or(1.0, |t| t.time)));
        self.event_marks(&mut p);
        p
    }

    /// The alarm, hover and replan markers of a time panel, each named once in the legend.
    pub fn event_marks(&self, panel: &mut Panel) {
        let mut alarm_named = false;
        for e in self.events {
            match e.kind {
                EventKind::Alarm { joint, .. } => {
                    let label = if alarm_named {
                        String::new()
                    } else {
                        format!("alarm (joint {joint})")
                    };
                    alarm_named = true;
                    panel.vlines.push(Marker {
                        at: e.time,
                        label,
                        colour: ALARM,
                    });
                }
                EventKind::Hover { duration } => {
                    let label = if panel.spans.is_empty() {
                        "hover while replanning".into()
                    } else {
                        String::new()
                    };
                    panel.spans.push((e.time, e.time + duration, label));
                }
                _ => {}
            }
        }
        let mut named = false;
        for e in self.events {
            if let EventKind::Replan { .. } = e.kind {
                panel.vlines.push(Marker {
                    at: e.time + self.latency,
                    label: if named {
                        String::new()
                    } else {
                        "new plan takes over".into()
                    },
                    colour: REPLAN,
                });
                named = true;
            }
        }
    }

    /// The whole run at a glance: positions, velocities, integrated errors and torque commands
    /// (10 ms means, the drives' stall torques dashed) of `joints`.
    pub fn overview(&self, title: String, arm: &ArmModel, joints: &[usize]) -> Figure {
        let ticks = self.ticks;
        let mut pos = self.time_panel(
            "positions: planned (dashed) and true (drive shaft)",
            "position (rad)",
        );
        let mut vel = self.time_panel("velocities: planned (dashed) and true", "velocity (rad/s)");
        let mut err = self.time_panel(
            "integrated error: what sounds the alarm",
            "integrated error (mrad)",
        );
        let mut cmd = self.time_panel(
            "torque commands, 10 ms means (stall torques dashed)",
            "torque (N·m)",
        );
        for &j in joints {
            let c = j % 6;
            pos.series.push(Series::new(
                format!("joint {j}"),
                ticks
                    .iter()
                    .map(|t| (t.time, t.motor_position[j]))
                    .collect(),
                Style::Line,
                c,
            ));
            pos.series.push(Series::new(
                String::new(),
                ticks
                    .iter()
                    .map(|t| (t.time, t.reference[j].position))
                    .collect(),
                Style::Dashed,
                c,
            ));
            vel.series.push(Series::new(
                format!("joint {j}"),
                ticks
                    .iter()
                    .map(|t| (t.time, t.motor_velocity[j]))
                    .collect(),
                Style::Line,
                c,
            ));
            vel.series.push(Series::new(
                String::new(),
                ticks
                    .iter()
                    .map(|t| (t.time, t.reference[j].velocity))
                    .collect(),
                Style::Dashed,
                c,
            ));
            err.series.push(Series::new(
                format!("joint {j}"),
                ticks
                    .iter()
                    .map(|t| (t.time, 1e3 * t.integrated_error[j]))
                    .collect(),
                Style::Line,
                c,
            ));
            cmd.series.push(Series::new(
                format!("joint {j}"),
                moving_mean(
                    &ticks
                        .iter()
                        .map(|t| (t.time, t.command[j]))
                        .collect::<Vec<_>>(),
                    10,
                ),
                Style::Line,
                c,
            ));
            if let Some(jm) = arm.joints().get(j) {
                cmd.hlines.push(Marker {
                    at: jm.drive.max_torque(),
                    label: String::new(),
                    colour: c,
                });
            }
        }
        let limit = self.alarm_limit();
        err.hlines.push(Marker {
            at: 1e3 * limit,
            label: format!("alarm limit {:.0} mrad", 1e3 * limit),
            colour: ALARM,
        });
        err.hlines.push(Marker {
            at: -1e3 * limit,
            label: String::new(),
            colour: ALARM,
        });
        Figure {
            title,
            panels: vec![pos, vel, err, cmd],
            columns: 2,
        }
    }

    /// Joint `j`'s velocity: the tachometer's reading, the true drive shaft's and the plan's.
    pub fn velocity(&self, j: usize, panel_title: &str, figure_title: &str, noise: f64) -> Figure {
        let ticks = self.ticks;
        let mut p = self.time_panel(panel_title, "velocity (rad/s)");
        p.series.push(Series::new(
            format!("tachometer reading ({:.0} % noise)", 100.0 * noise),
            ticks
                .iter()
                .map(|t| (t.time, t.measured_velocity[j]))
                .collect(),
            Style::Dots,
            GREY,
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
        p.series.push(Series::new(
            "planned velocity",
            ticks
                .iter()
                .map(|t| (t.time, t.reference[j].velocity))
                .collect(),
            Style::Dashed,
            1,
        ));
        Figure {
            title: figure_title.into(),
            panels: vec![p],
            columns: 1,
        }
    }

    /// Joint `j`'s cumulative error: the integrated velocity error the supervisor watches, and
    /// the alarm limit.
    pub fn cumulative_error(&self, j: usize, panel_title: &str, figure_title: &str) -> Figure {
        let limit = self.alarm_limit();
        let mut p = self.time_panel(panel_title, "integrated velocity error (rad)");
        p.series.push(Series::new(
            "integrated error (plan − encoder)",
            self.ticks
                .iter()
                .map(|t| (t.time, t.integrated_error[j]))
                .collect(),
            Style::Line,
            0,
        ));
        p.hlines.push(Marker {
            at: limit,
            label: format!("alarm limit ±{:.0} mrad", 1e3 * limit),
            colour: ALARM,
        });
        p.hlines.push(Marker {
            at: -limit,
            label: String::new(),
            colour: ALARM,
        });
        Figure {
            title: figure_title.into(),
            panels: vec![p],
            columns: 1,
        }
    }
}

/// The mean of each point's `n` newest values (a trailing moving average), for curves whose
/// tick-to-tick noise hides their course.
pub fn moving_mean(points: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    let mut sum = 0.0;
    points
        .iter()
        .enumerate()
        .map(|(k, &(t, y))| {
            sum += y;
            if k >= n {
                sum -= points[k - n].1;
            }
            (t, sum / (k + 1).min(n) as f64)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trailing mean against sums done by hand (catches a window one too long or short, or
    /// a mean over the wrong count at the start).
    #[test]
    fn moving_mean_is_the_trailing_mean() {
        let pts: Vec<(f64, f64)> = [1.0, 2.0, 6.0, 3.0, 5.0]
            .iter()
            .enumerate()
            .map(|(k, &y)| (k as f64, y))
            .collect();
        let m = moving_mean(&pts, 3);
        let want = [1.0, 1.5, 3.0, 11.0 / 3.0, 14.0 / 3.0];
        for (k, (&(t, y), w)) in m.iter().zip(want).enumerate() {
            assert_eq!(t, k as f64);
            assert!((y - w).abs() < 1e-12, "{k}: {y} vs {w}");
        }
    }
}
