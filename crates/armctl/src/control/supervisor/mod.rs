//! The tracking supervisor of chapter 6 ("a recipe for coordinating tracking feedback among N
//! joints"): it watches each joint's integrated error, sounds the alarm when one passes its
//! limit, decides what slope that joint can really manage, eases it off, and has the controller
//! replan every joint from the measured state.
//!
//! # What the joint could really do
//!
//! The paper decides "what slope can be expected of it based on how long it had taken to change
//! its velocity by so much". With 20 % noise on the tachometer, a difference of two velocity
//! readings is useless; the encoder, read every tick, is exact to a few counts. So the
//! supervisor keeps the last [`HISTORY`] ticks of each joint (time, encoder position, the
//! planned acceleration, whether its command was clamped) and, at the alarm, fits
//! `p(t) = c₀ + c₁·t + c₂·t²` by least squares to the encoder positions of the joint's last
//! acceleration phase (the ticks in which its plan asked for an acceleration of the sign it asked
//! for last). The achieved slope is `2·c₂` along the asked direction: the velocity change over
//! the time it took, measured with every sample of the phase. Where the command was clamped for
//! at least [`SupervisorOptions::min_samples`] ticks of that phase, only those ticks are fitted:
//! there the joint gave all it had, so that is what it can do. The velocity the joint reached is
//! the fit's derivative at its last sample.
//!
//! Where the alarm comes while the plan coasts (no acceleration asked), the joint could not keep
//! the planned speed: its speed over the coast (a fit of the same kind) is what it can do, and
//! the velocity limit is eased instead.
//!
//! # Easing, and why the sequence converges
//!
//! The new limit is `(1 − ease)` times the estimate (the paper's 20 %), and never more than
//! `(1 − ease)` times the limit in force, so every alarm of a joint lowers its limit by at least
//! that factor; it is never lowered below `min_fraction` of the limit the move started with.
//! A move may be replanned at most `max_replans` times; an alarm past that, or on a joint already
//! at its floor, is a fault, not another replan.
//!
//! # Decisions apart from actions
//!
//! The controller gathers a tick's inputs into a `Watch` (the reference, the measured
//! positions, each drive's clamp, the alarm limits, the history) and asks: which joints are in
//! alarm (`detect_paper`, `detect_saturated`, `detect_predicted`), what that leads to (`decide`:
//! go on, abort, fault past the replan bound, or replan, a `Decision`) and the limits each
//! joint in alarm gets (`ease_paper`, `ease_scaled`). What is decided here is a function of
//! those inputs; the controller does what follows (the events, the mode it enters, the replan).

use crate::control::events::Estimate;
use crate::plan::JointState;
use crate::MAX_DOF;

/// Ticks of history the supervisor keeps per joint.
pub const HISTORY: usize = 256;

/// Longest gap (ticks) in a saturated run: with 20 % noise on the velocity the D term pulls the
/// command back inside its limit now and then while the drive, on average, stays saturated.
pub const SATURATION_GAP: usize = 5;

/// What an alarm leads to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum AlarmAction {
    /// The paper's recipe: estimate, ease, replan every joint.
    Replan,
    /// What the common industrial trajectory controller does when a joint's path error passes
    /// its tolerance: abort the move (and the queue) and hold the measured position.
    AbortAndHold,
}

/// On what the supervisor sounds the alarm, and how it replans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SupervisorMode {
    /// The paper's recipe: an alarm when a joint's integrated error passes its limit (or early,
    /// on a saturated drive shown to fall short); the slope or speed it achieved estimated and
    /// eased by `ease`, every joint replanned; repeated until the plan can be followed.
    Paper,
    /// On feasibility: lag is the servo's and the observer's to remove, so no alarm while the
    /// drives have margin. An alarm when a drive has been saturated against its error (for
    /// `saturation_ticks` ticks, the error past its limit), when the error passes ten times its
    /// limit, or (with [`SupervisorOptions::predict`]) when the rest of the plan is predicted to
    /// need more torque than a drive can
    /// give (the nominal model plus the observer's load estimate, checked every
    /// [`FEASIBILITY_PERIOD`] ticks). The replan then takes, per joint, the smallest
    /// time-scaling of the remaining plan that fits every torque limit with the
    /// `acceleration_margin` (velocity limit ÷ k, acceleration limit ÷ k²): one replan where one
    /// suffices.
    Feasibility,
}

/// Ticks between two predictions of the remaining plan's torques
/// ([`SupervisorMode::Feasibility`]).
pub const FEASIBILITY_PERIOD: usize = 20;

/// Instants of the remaining plan whose torques are checked ([`SupervisorMode::Feasibility`]).
pub const FEASIBILITY_SAMPLES: usize = 8;

/// How the supervisor decides.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SupervisorOptions {
    /// Whether it runs at all (off: the servo follows the plan it was given, whatever happens).
    pub enabled: bool,
    /// On what it sounds the alarm and how it replans.
    #[serde(default = "paper_mode")]
    pub mode: SupervisorMode,
    /// In [`SupervisorMode::Feasibility`], also predict every [`FEASIBILITY_PERIOD`] ticks
    /// whether the rest of the plan fits the drives (the nominal model plus the observer's load
    /// estimate) and replan before a drive saturates. Off by default: on the published arms in
    /// MuJoCo the load estimate, which also carries the unmodelled armature's reaction, made
    /// false predictions whose replans cost more runs than they saved.
    #[serde(default)]
    pub predict: bool,
    /// What an alarm leads to.
    pub action: AlarmAction,
    /// The fraction the estimated slope is eased off by (dimensionless; the paper's 0.2).
    pub ease: f64,
    /// Floor of an eased limit, as a fraction of the limit the move started with.
    pub min_fraction: f64,
    /// Most replans in one move; an alarm past it is a fault.
    pub max_replans: u32,
    /// Time the controller waits, hovering, before the new plan takes over, s (the paper's
    /// planner took 20 ms; armctl's takes microseconds, so 0 replaces the plan at once).
    pub replan_latency: f64,
    /// Plan the replacement with the paper's no-overspeeding rule
    /// ([`PlanOptions::forbid_overspeed`](crate::plan::PlanOptions)).
    pub forbid_overspeed: bool,
    /// Fewest samples a slope is fitted to.
    pub min_samples: usize,
    /// Samples the state (position, velocity) a replan starts from is fitted to.
    pub state_samples: usize,
}

fn paper_mode() -> SupervisorMode {
    SupervisorMode::Paper
}

impl Default for SupervisorOptions {
    /// The paper's: on; 20 % ease; floor 2 % of the starting limit; 8 replans; no latency; overspeeding
    /// allowed; slopes fitted to at least 8 samples; the replan's start state to the last 8.
    fn default() -> Self {
        Self {
            enabled: true,
            mode: SupervisorMode::Paper,
            predict: false,
            action: AlarmAction::Replan,
            ease: 0.2,
            min_fraction: 0.02,
            max_replans: 8,
            replan_latency: 0.0,
            forbid_overspeed: false,
            min_samples: 8,
            state_samples: 8,
        }
    }
}

mod decide;
mod history;
#[cfg(test)]
mod tests;

pub(crate) use decide::*;
pub(crate) use history::*;
