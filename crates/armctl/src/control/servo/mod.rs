//! The servo of chapter 7: one PID per joint around the planned velocity.
//!
//! For joint `i` at tick `n`, with the reference `(p_d, v_d)` from the plan and the measured
//! `(p, v)`:
//!
//! * **P** on the *integrated velocity error* `E₁ = ∫(v_d − v) dt`. Integrated from the start of
//!   the reference it equals the position error `p_d − p`, and that is how it is computed here:
//!   from the encoder, so the tachometer's noise does not random-walk into it (integrating a
//!   velocity with 20 % noise drifts by milliradians over a move).
//! * **I** on the *double integral* `E₂`, in one of two forms ([`IntegralMode`]):
//!   - `Strict`: `E₂ = ∫ E₁ dt` (rad·s), accumulated every tick;
//!   - `Averaged { horizon: H }` (the paper's choice, "to *average* rather than to strictly
//!     *integrate*"): `E₂ = H · mean(E₁)` over the last `H` seconds, or over the time since the
//!     servo started averaging while that is shorter. A window that is full gives exactly the
//!     strict integral over the last `H` s; a window that is filling scales the integral so far
//!     up by `H/τ`, so the term takes effect at once (at the first tick `E₂ = H·E₁`) and yet,
//!     forgetting errors older than `H`, it cannot drive the error violently late in a move.
//!     Its steady state is proportional (`E₂ = H·E₁`), so while holding a target the servo
//!     integrates strictly (configurable): only a true integrator removes the steady error a
//!     gravity load leaves.
//! * **D** on the velocity error `v_d − v` (the tachometer, optionally smoothed by the paper's
//!   [running averager](super::RunningAverager) on the velocity input).
//!
//! `u = K_p·E₁ + K_i·E₂ + K_d·(v_d − v) + feed-forward + bumpless offset`, clamped to what the
//! drive can deliver — `±max_torque`, and in the direction of motion
//! `max_torque·(1 − |ω|/ω₀)` where the drive has a no-load speed `ω₀` (its back-EMF; `ω` the
//! encoder's speed over the last four ticks) — then optionally passed through the running
//! averager on the command output. Clamping at the drive's real limit is what keeps the
//! integrator from winding up behind a back-EMF-limited drive, and what tells the supervisor
//! that a joint has nothing more to give.
//!
//! **Torque-rate limit** (optional, off unless the controller is given `max_torque_rate`): the
//! very last stage keeps each command within `max_torque_rate·dt` of the last one sent, so no
//! switch, fault, noise spike or fade-out steps the motor's current faster than the drive
//! allows (research arms typically refuse more than 1000 N·m/s).
//!
//! **Anti-windup** (conditional integration): while the last command was clamped, or held back
//! by the rate limit, errors that would push it further the same way are not integrated.
//!
//! **Bumpless switching**: when the reference is replaced (a replan, hover entry or exit, a new
//! move), [`Servo::realign`] makes the next command equal the last one exactly; the difference
//! between what the new reference asks and the last command is kept as an offset that fades
//! with the time constant `bumpless_time_constant` (so it changes the command by at most
//! `offset·dt/τ` per tick). The integrators themselves are not disturbed.
//!
//! Units: gains in N·m/rad (P), N·m/(rad·s) (I), N·m·s/rad (D) (N/m, N/(m·s), N·s/m for a
//! prismatic joint); torques in N·m; times in s. No allocation, bounded work per tick.

use super::averager::RunningAverager;
use crate::plan::JointState;
use crate::MAX_DOF;

/// Longest averaging window of [`IntegralMode::Averaged`], in ticks.
pub const MAX_WINDOW: usize = 512;

/// PID gains of one joint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointGains {
    /// On the integrated velocity error (the position error), N·m/rad.
    pub proportional: f64,
    /// On the double integral of the velocity error, N·m/(rad·s).
    pub integral: f64,
    /// On the velocity error, N·m·s/rad.
    pub derivative: f64,
}

/// How the I term's double integral is formed (see the [module doc](self)).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum IntegralMode {
    /// `∫ E₁ dt`, every tick.
    Strict,
    /// `H · mean(E₁)` over the last `horizon` seconds (or the time so far while shorter).
    Averaged {
        /// The window `H`, s (at most [`MAX_WINDOW`] ticks).
        horizon: f64,
    },
}

/// Where the paper's running averager sits, if anywhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Smoothing {
    /// No smoothing (the paper's final choice, and the default).
    Off,
    /// On the measured velocity before the D term, memory length `a` (0 ..= 32).
    VelocityInput(usize),
    /// On the torque command after the clamp, memory length `a` (0 ..= 32).
    CommandOutput(usize),
}

/// Where the D term's velocity comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum VelocitySource {
    /// The tachometer reading (the paper's choice; its noise reaches the motors through `K_d`).
    Tachometer,
    /// The encoder's difference over one tick, `(p_n − p_{n−1})/dt`: half a tick late and
    /// quantised to one count per tick, but free of the tachometer's noise. The paper advised
    /// against it for a coarse encoder; a fine one (the VIC-ARM model's 400 000 counts per joint
    /// turn give 0.016 rad/s at 1 kHz) makes it the quieter signal above a few hundredths of a
    /// rad/s.
    EncoderDifference,
    /// The [observer](super::observer)'s estimate: the encoder, the tachometer and the command
    /// fused through the nominal model (needs the controller's observer on).
    Observer,
}

/// Feed-forward terms. All use the controller's *nominal* model: the arm's own links and
/// drives, never a payload it was not told of (`payload` adds the one it has identified). The paper's scheme uses none (it vowed to use no
/// a-priori knowledge of the load); the default scheme uses the whole model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct FeedForward {
    /// `(M(q) + armature)·q̈_d`: the planned acceleration through the nominal inertia.
    pub acceleration: bool,
    /// `g(q)`: gravity of the nominal arm at the measured pose.
    pub gravity: bool,
    /// The whole nominal model at the planned state: inverse dynamics
    /// `M(q_d)·q̈_d + C(q_d, q̇_d)·q̇_d + g(q_d)` (the coupled inertia, not its diagonal), the
    /// drives' armature `J_a·q̈_d` and the friction the model has (viscous `b·q̇_d`, Coulomb
    /// `τ_c·tanh(q̇_d/0.01 rad/s)`), N·m. Replaces `acceleration` and `gravity` where set.
    #[serde(default)]
    pub model: bool,
    /// With `model`: the payload the controller has identified (its
    /// [payload identification](super::payload), once the estimate is ready) added at the planned
    /// state, `Y(q_d, q̇_d, q̈_d)·φ̂` N·m. Needs the identification on; off, the feed-forward
    /// carries no load it was not told of. Off by default: where the drives have armature or
    /// friction the model lacks, the identification fits them as a payload and feeding that
    /// forward costs more than it gains (BENCHMARKS.md: 27 % of runs completed on five
    /// published arms in MuJoCo against 55 %).
    #[serde(default)]
    pub payload: bool,
}

/// How the servo computes (everything but the gains, which are per joint).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ServoOptions {
    /// The I term's form while a move runs.
    pub integral: IntegralMode,
    /// Integrate strictly while holding a target (removes the steady error of a gravity load).
    pub strict_integral_when_holding: bool,
    /// The running averager, if any.
    pub smoothing: Smoothing,
    /// The D term's velocity.
    pub velocity: VelocitySource,
    /// Feed-forward terms.
    pub feedforward: FeedForward,
    /// Fade time constant of the bumpless offset, s.
    pub bumpless_time_constant: f64,
    /// While holding, errors smaller than this (rad) are not integrated: with stiction, an
    /// integrator that keeps nudging a joint resting just off its target winds up until the
    /// joint breaks away and overshoots, over and over (the limit cycle of chapter 4).
    pub integral_deadband: f64,
    /// Scale each joint's gains with its effective inertia at the measured pose (the mass
    /// matrix's diagonal plus armature, against its value at the pose the gains were made for),
    /// so a wrist or an arm stretched and folded keep the bandwidth they were tuned to.
    #[serde(default)]
    pub gain_schedule: bool,
    /// Feedback through the nominal mass matrix: each joint's PID term, divided by its
    /// effective inertia (an acceleration, rad/s²), is mapped to torques by the whole mass
    /// matrix (armature on its diagonal), `τ_fb = M(q)·J⁻¹·u_pid`, so that a joint's
    /// correction also carries what its acceleration asks of the joints coupled to it. The
    /// diagonal is the per-joint servo's own term; off, the servo is decoupled (the paper's).
    #[serde(default)]
    pub coupled_feedback: bool,
    /// The fastest rate the derivative loop's coupled modes may have, as a fraction of the
    /// control rate (dimensionless: the rate times `dt`); 0 (the default): no limit. Each
    /// joint's gains are made for its own inertia, the mass matrix's diagonal; where joints
    /// share their links (the Panda's first and third axes nearly in line), the nominal mass
    /// matrix's inverse is large along their difference and that shared mode runs faster
    /// than any joint's own, at 1 kHz fast enough to chatter between the torque limits. With a
    /// limit, the controller finds the largest eigenvalue of `M⁻¹·K_d` each tick (power
    /// iteration from the last tick's mode) and, where it passes `coupled_rate_limit/dt`,
    /// lowers the gains of that mode's joints, each as much as it takes part in it (then every
    /// gain evenly, where another mode is still too fast), to within the power iteration's
    /// accuracy (a fraction of a per mille at a steady pose).
    #[serde(default)]
    pub coupled_rate_limit: f64,
    /// While holding at a move's target (not in a fault's hold), an error the joint is closing —
    /// moving towards its target fast enough to reach it within this many seconds at its
    /// present speed — is not integrated (s; 0: every error integrated, the paper's servo).
    /// Against dry friction a joint settles by creeping; an integral that keeps growing through
    /// the slow approach carries it past its target and back, for seconds. A joint stuck off
    /// target (no speed) is integrated as before.
    #[serde(default)]
    pub integral_closing_horizon: f64,
}

impl Default for ServoOptions {
    /// The paper's servo: strict I, strict when holding, no smoothing, the tachometer, no
    /// feed-forward, fixed gains, 20 ms fade, a 0.5 mrad dead band while holding.
    fn default() -> Self {
        Self {
            integral: IntegralMode::Strict,
            strict_integral_when_holding: true,
            smoothing: Smoothing::Off,
            velocity: VelocitySource::Tachometer,
            feedforward: FeedForward::default(),
            bumpless_time_constant: 0.02,
            integral_deadband: 5e-4,
            gain_schedule: false,
            coupled_feedback: false,
            coupled_rate_limit: 0.0,
            integral_closing_horizon: 0.0,
        }
    }
}

/// The state of one joint's servo.
#[derive(Debug, Clone, Copy)]
struct JointServo {
    /// Strict double integral, rad·s.
    strict: f64,
    /// Averaging window of E₁ samples (rad), a ring.
    window: [f64; MAX_WINDOW],
    /// Sum of the window's samples, rad.
    window_sum: f64,
    head: usize,
    filled: usize,
    /// The bumpless offset, N·m.
    offset: f64,
    /// Last command, N·m.
    last: f64,
    /// Whether the last command (before smoothing) was clamped, and to which side.
    clamped: f64,
    /// Whether the last command was held back by the torque-rate limit, and to which side.
    slewed: f64,
    /// Integration stopped (a joint found stalled: no pushing harder against what stops it).
    frozen: bool,
    velocity_filter: RunningAverager,
    command_filter: RunningAverager,
    /// The last terms, for logs: E₁ (rad), E₂ (rad·s).
    e1: f64,
    e2: f64,
    /// The last four measured positions, rad (NaN before there are so many), a ring.
    positions: [f64; 4],
    slot: usize,
}

impl JointServo {
    fn new(smoothing: Smoothing) -> Self {
        let (vm, cm) = match smoothing {
            Smoothing::Off => (0, 0),
            Smoothing::VelocityInput(a) => (a, 0),
            Smoothing::CommandOutput(a) => (0, a),
        };
        Self {
            strict: 0.0,
            window: [0.0; MAX_WINDOW],
            window_sum: 0.0,
            head: 0,
            filled: 0,
            offset: 0.0,
            last: 0.0,
            clamped: 0.0,
            slewed: 0.0,
            frozen: false,
            velocity_filter: RunningAverager::with_memory(vm),
            command_filter: RunningAverager::with_memory(cm),
            e1: 0.0,
            e2: 0.0,
            positions: [f64::NAN; 4],
            slot: 0,
        }
    }
}

/// Which form the I term takes now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Moving,
    Holding,
}

/// The servo of every joint of an arm.
#[derive(Debug, Clone)]
pub struct Servo {
    dof: usize,
    dt: f64,
    gains: [JointGains; MAX_DOF],
    /// Each joint's gain factor (its effective inertia against the one the gains were made for).
    scale: [f64; MAX_DOF],
    max_torque: [f64; MAX_DOF],
    /// The torque-rate limit as the largest change of the command in one tick, N·m (∞: none).
    max_step: [f64; MAX_DOF],
    no_load_speed: [f64; MAX_DOF],
    options: ServoOptions,
    window_len: usize,
    fade: f64,
    phase: Phase,
    realign: bool,
    /// With [`ServoOptions::coupled_feedback`]: `M(q)·J⁻¹` at the measured pose (row-major,
    /// unit diagonal), what maps the PID terms to torques; `coupled` false where the controller
    /// could not give it this tick (the terms then go out as they are).
    coupling: [f64; MAX_DOF * MAX_DOF],
    coupled: bool,
    /// Whether the hold is the settling at a move's target, where
    /// [`ServoOptions::integral_closing_horizon`] applies (not a fault's hold).
    settling: bool,
    joints: [JointServo; MAX_DOF],
}

impl Servo {
    /// A servo for `gains.len()` joints at period `dt` (s), commands clamped to
    /// `±max_torque[i]` (N·m), derated with speed towards `no_load_speed[i]` (rad/s; infinite
    /// for none). The caller (the controller) has validated every number. No torque-rate
    /// limit: see [`Servo::with_torque_rate`].
    pub(crate) fn new(
        dt: f64,
        gains: &[JointGains],
        max_torque: &[f64],
        no_load_speed: &[f64],
        options: ServoOptions,
    ) -> Self {
        let dof = gains.len();
        let mut g = [JointGains {
            proportional: 0.0,
            integral: 0.0,
            derivative: 0.0,
        }; MAX_DOF];
        g[..dof].copy_from_slice(gains);
        let mut t = [0.0; MAX_DOF];
        t[..dof].copy_from_slice(max_torque);
        let mut w0 = [f64::INFINITY; MAX_DOF];
        w0[..dof].copy_from_slice(no_load_speed);
        let window_len = match options.integral {
            IntegralMode::Averaged { horizon } => {
                ((horizon / dt).round() as usize).clamp(1, MAX_WINDOW)
            }
            IntegralMode::Strict => 1,
        };
        Self {
            dof,
            dt,
            gains: g,
            scale: [1.0; MAX_DOF],
            max_torque: t,
            max_step: [f64::INFINITY; MAX_DOF],
            no_load_speed: w0,
            options,
            window_len,
            fade: (-dt / options.bumpless_time_constant).exp(),
            phase: Phase::Moving,
            realign: false,
            coupling: [0.0; MAX_DOF * MAX_DOF],
            coupled: false,
            settling: true,
            joints: [JointServo::new(options.smoothing); MAX_DOF],
        }
    }

    /// The same servo with each joint's command changing by at most `max_rate[i]` (N·m/s,
    /// positive; ∞ for no limit) a second: `max_rate[i]·dt` N·m a tick, the last stage of the
    /// command (after the torque clamp and the output averager).
    pub(crate) fn with_torque_rate(mut self, max_rate: &[f64]) -> Self {
        for (step, &r) in self.max_step.iter_mut().zip(max_rate) {
            *step = r * self.dt;
        }
        self
    }

    /// The largest change of each joint's command in one tick, N·m (∞: no torque-rate limit).
    pub fn max_step(&self, joint: usize) -> f64 {
        self.max_step[joint]
    }

    /// Take `last` (N·m) as the commands last sent, keeping everything else: after the
    /// controller sent commands the servo did not compute (a fade-out), so that the next
    /// realigned command continues from them and the rate limit counts from them.
    pub(crate) fn set_last(&mut self, last: &[f64]) {
        for (j, &u) in self.joints[..self.dof].iter_mut().zip(last) {
            j.last = u;
        }
    }

    /// Stop (or resume) integrating `joint`'s errors; its I term keeps the value it has.
    pub(crate) fn freeze_integral(&mut self, joint: usize, frozen: bool) {
        self.joints[joint].frozen = frozen;
    }

    /// Scale each joint's gains by `scale[i]` (dimensionless, positive) from the next command on.
    pub(crate) fn schedule(&mut self, scale: &[f64]) {
        self.scale[..scale.len()].copy_from_slice(scale);
    }

    /// Map the next commands' PID terms through `coupling` (`M(q)·J⁻¹`, row-major, the
    /// servo's joint count squared; see [`ServoOptions::coupled_feedback`]), or, with `None`,
    /// send them out as they are.
    pub(crate) fn set_coupling(&mut self, coupling: Option<&[f64]>) {
        self.coupled = coupling.is_some();
        if let Some(c) = coupling {
            self.coupling[..c.len()].copy_from_slice(c);
        }
    }

    /// The gains `joint` was configured with, before any schedule.
    pub(crate) fn base_gains(&self, joint: usize) -> JointGains {
        self.gains[joint]
    }

    /// The gains in force for `joint` (the configured gains times its schedule factor).
    pub fn gains(&self, joint: usize) -> JointGains {
        let (g, k) = (self.gains[joint], self.scale[joint]);
        JointGains {
            proportional: k * g.proportional,
            integral: k * g.integral,
            derivative: k * g.derivative,
        }
    }

    /// The options it runs with.
    pub fn options(&self) -> &ServoOptions {
        &self.options
    }

    /// Start every joint afresh (integrators, windows, filters and the position history
    /// emptied) with `last` (N·m) as its last command: after a command that was not a
    /// finite number, so that nothing non-finite stays in the servo's state.
    pub(crate) fn reset_last(&mut self, last: &[f64]) {
        let smoothing = self.options.smoothing;
        for (j, &u) in self.joints[..self.dof].iter_mut().zip(last) {
            *j = JointServo::new(smoothing);
            j.last = u;
        }
        self.realign = true;
    }

    /// Make the next command continue the last one exactly (the reference is being replaced);
    /// see the [module doc](self).
    pub fn realign(&mut self) {
        self.realign = true;
    }

    /// Whether a hold is the settling at a move's target (true, the default), where the closing
    /// horizon applies, or another hold (a fault's, where the arm is held wherever it was).
    pub(crate) fn set_settling(&mut self, settling: bool) {
        self.settling = settling;
    }

    /// Switch between the moving and the holding form of the I term, keeping the term's value
    /// (so the command does not step).
    pub(crate) fn set_holding(&mut self, holding: bool) {
        let want = if holding && self.options.strict_integral_when_holding {
            Phase::Holding
        } else {
            Phase::Moving
        };
        if want == self.phase {
            return;
        }
        let averaged = matches!(self.options.integral, IntegralMode::Averaged { .. });
        for j in &mut self.joints[..self.dof] {
            if averaged {
                if want == Phase::Holding {
                    // the strict integral takes over the averaged term's value
                    j.strict = j.e2;
                } else {
                    // a full window whose integral is the strict one's value
                    let n = self.window_len;
                    let each = j.strict / (n as f64 * self.dt);
                    j.window[..n].fill(each);
                    j.window_sum = each * n as f64;
                    j.head = 0;
                    j.filled = n;
                }
            }
        }
        self.phase = want;
    }

    /// Integrated velocity error E₁ of each joint at the last tick, rad.
    pub fn integrated_error(&self, joint: usize) -> f64 {
        self.joints[joint].e1
    }

    /// Double integral E₂ of each joint at the last tick (strict or averaged), rad·s.
    pub fn double_integral(&self, joint: usize) -> f64 {
        self.joints[joint].e2
    }

    /// Whether the last command of `joint` was clamped at its torque limit: +1 at the upper
    /// limit, −1 at the lower, 0 inside.
    pub fn saturation(&self, joint: usize) -> f64 {
        self.joints[joint].clamped
    }

    /// The last command of `joint`, N·m.
    pub fn last_command(&self, joint: usize) -> f64 {
        self.joints[joint].last
    }

    /// One tick: the reference `reference[i]` (rad, rad/s), the measured positions (rad) and
    /// velocities (rad/s; the observer's estimates where the D term takes those), and a feed-forward torque per joint (N·m) → the commands (N·m) into
    /// `out`. All slices have the servo's joint count.
    pub(crate) fn command(
        &mut self,
        reference: &[JointState],
        position: &[f64],
        velocity: &[f64],
        feedforward: &[f64],
        out: &mut [f64],
    ) {
        let realign = core::mem::take(&mut self.realign);
        let dt = self.dt;
        let holding_strict = self.phase == Phase::Holding;
        let averaged = match self.options.integral {
            IntegralMode::Averaged { .. } => !holding_strict,
            IntegralMode::Strict => false,
        };
        let n_window = self.window_len;
        let n = self.dof;
        let (reference, position, velocity, feedforward, out) = (
            &reference[..n],
            &position[..n],
            &velocity[..n],
            &feedforward[..n],
            &mut out[..n],
        );
        // each joint's PID term (N·m) and shaft speed (rad/s), then the output stage
        let mut pid = [0.0; MAX_DOF];
        let mut speeds = [0.0; MAX_DOF];
        for i in 0..n {
            let g = self.gains(i);
            let j = &mut self.joints[i];
            let e1 = reference[i].position - position[i];
            let last = j.positions[(j.slot + 3) % 4];
            let fourth = j.positions[j.slot];
            let raw_v = match self.options.velocity {
                VelocitySource::Tachometer | VelocitySource::Observer => velocity[i],
                VelocitySource::EncoderDifference if last.is_finite() => (position[i] - last) / dt,
                VelocitySource::EncoderDifference => velocity[i],
            };
            // the shaft's speed for the drive's limit: the encoder over four ticks
            let speed = if fourth.is_finite() {
                (position[i] - fourth) / (4.0 * dt)
            } else {
                velocity[i]
            };
            j.positions[j.slot] = position[i];
            j.slot = (j.slot + 1) % 4;
            let v = j.velocity_filter.filter(raw_v);
            let ev = reference[i].velocity - v;
            // holding, an error the joint is closing (moving towards its target fast enough to
            // reach it within the horizon) is left to the P and D terms
            let closing = holding_strict
                && self.settling
                && e1.abs() < e1.signum() * v * self.options.integral_closing_horizon;
            // conditional integration: nothing that would deepen the clamp
            let integrate = !(j.clamped != 0.0 && j.clamped * e1 > 0.0)
                && !(j.slewed != 0.0 && j.slewed * e1 > 0.0)
                && !j.frozen
                && !(holding_strict && e1.abs() < self.options.integral_deadband)
                && !closing;
            let e2 = if averaged {
                if integrate {
                    if j.filled == n_window {
                        j.window_sum -= j.window[j.head];
                    } else {
                        j.filled += 1;
                    }
                    j.window[j.head] = e1;
                    j.window_sum += e1;
                    j.head += 1;
                    if j.head == n_window {
                        j.head = 0;
                        // recompute once per wrap so rounding cannot accumulate
                        j.window_sum = j.window[..j.filled].iter().sum();
                    }
                }
                if j.filled == 0 {
                    0.0
                } else {
                    n_window as f64 * dt * j.window_sum / j.filled as f64
                }
            } else {
                if integrate {
                    j.strict += e1 * dt;
                }
                j.strict
            };
            j.e1 = e1;
            j.e2 = e2;
            pid[i] = g.proportional * e1 + g.integral * e2 + g.derivative * ev;
            speeds[i] = speed;
        }
        if self.coupled && self.options.coupled_feedback {
            let c = &self.coupling;
            let mapped: [f64; MAX_DOF] = core::array::from_fn(|r| {
                if r < n {
                    (0..n).map(|k| c[r * n + k] * pid[k]).sum()
                } else {
                    0.0
                }
            });
            pid = mapped;
        }
        for i in 0..n {
            let tmax = self.max_torque[i];
            let speed = speeds[i];
            let j = &mut self.joints[i];
            let raw = pid[i] + feedforward[i];
            j.offset *= self.fade;
            if realign {
                j.offset = j.last - raw;
            }
            let want = raw + j.offset;
            let w0 = self.no_load_speed[i];
            let derate = if w0.is_finite() {
                (1.0 - speed.abs() / w0).max(0.0)
            } else {
                1.0
            };
            let hi = if speed > 0.0 { tmax * derate } else { tmax };
            let lo = if speed < 0.0 { -tmax * derate } else { -tmax };
            let u = want.clamp(lo, hi);
            j.clamped = if want > hi {
                1.0
            } else if want < lo {
                -1.0
            } else {
                0.0
            };
            let u = j.command_filter.filter(u);
            // the torque-rate limit, last: nothing after it may step the command
            let step = self.max_step[i];
            let v = u.clamp(j.last - step, j.last + step);
            j.slewed = if u > v {
                1.0
            } else if u < v {
                -1.0
            } else {
                0.0
            };
            let u = v;
            j.last = u;
            out[i] = u;
        }
    }
}

#[cfg(test)]
mod tests;
