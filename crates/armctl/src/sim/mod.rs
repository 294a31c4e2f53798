//! The simulated plant: rigid-body dynamics plus drives, friction with stiction, backlash,
//! brakes, payload, medium and sensors, advanced at a fixed control period.
//!
//! It is the arm of the 1976 working paper as a controller meets it: gravity and Coriolis
//! coupling, an inertia that changes tenfold with the pose, viscous drag, stiction, gear
//! backlash, current saturation and early velocity saturation, a tachometer whose noise grows
//! with speed, brakes that let a gravity-loaded limb fall when they release, unknown loads, and
//! a tank of water.
//!
//! # Shape
//!
//! Model and data are split as in MuJoCo: a [`Plant`] owns an immutable [`PlantConfig`] and
//! its own [`ArmModel`](crate::arm::ArmModel) (whose payload is the plant's own and is never
//! told to a controller), and what changes as it runs: the true [`PlantState`], the payload and
//! the medium, the sensors' delay ring and the noise generator, all of which
//! [`Plant::snapshot`] takes and [`Plant::restore`] puts back, so that several controllers can
//! be run from one state and a run replayed bit for bit. [`Plant::step`] takes one torque
//! command (N·m or N per joint) and advances one control period `dt` (1 ms by default);
//! [`Plant::measure`] returns what the sensors read, as the neutral
//! [`signals::Measurement`](crate::signals::Measurement) any controller reads (from this plant,
//! a MuJoCo model or hardware alike). Neither allocates, locks or does I/O, and both do bounded
//! work; the same seed gives the same run bit for bit (the noise comes from a self-contained
//! xoshiro256**).
//!
//! ```
//! use armctl::arm::{ArmModel, Payload};
//! use armctl::sim::{Plant, PlantConfig};
//!
//! let mut plant = Plant::new(ArmModel::puma560(), PlantConfig::default(), 7)?;
//! // A load the controller is not told of.
//! plant.set_payload(Payload::from_components(4.0, [0.0, 0.0, 0.05], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]))?;
//! for _ in 0..100 {
//!     let reading = plant.measure();
//!     let torque: Vec<f64> = reading.velocity.iter().map(|v| -5.0 * v).collect();
//!     plant.step(&torque)?;
//! }
//! assert!((plant.state().time - 0.1).abs() < 1e-12);
//! # Ok::<(), armctl::sim::SimError>(())
//! ```
//!
//! # Model equations (all at the joint side: rad, N·m; prismatic joints read m, N)
//!
//! **Rigid body.** `M(q)·q̈ + h(q, q̇) = τ_link`, with `M` from [`mass_matrix`] and `h` (gravity,
//! Coriolis, centrifugal, including the plant's payload) from [`inverse_dynamics`] at `q̈ = 0`.
//! Both are evaluated once per control period, at its start, and held over its sub-steps.
//!
//! **Drive.** The amplifier delivers current `i = τ_cmd/(K_t·G)` clamped to `±I_max`, so the
//! torque saturates at the stall torque `τ_max = K_t·I_max·G`. Back-EMF: in the direction of
//! the drive shaft's motion `ω`, the torque available shrinks linearly to zero at the no-load
//! speed `ω₀`: `τ ≤ τ_max·max(0, 1 − |ω|/ω₀)` when `τ` and `ω` have the same sign; against the
//! motion the limit stays `τ_max`. The rotor inertia `J_a = J_m·G²` sits on the motor side of
//! the backlash when the joint has backlash; otherwise it is added to `M`'s diagonal.
//!
//! **Friction** (on the drive shaft: the motor side when there is backlash, else the joint):
//! viscous `−B·G²·ω`, plus dry friction solved by a time-stepping, Karnopp-like scheme: a
//! moving coordinate feels kinetic (Coulomb) friction `−sign(ω)·F_c±`; a coordinate at rest, or
//! one whose kinetic friction would carry it through zero within the sub-step, is held at zero
//! velocity if the holding torque that needs is within its breakaway `F_s±`. All joints held at
//! once are solved together with the coupled inverse inertia `W` (`M⁻¹` over the joints, `1/J_a`
//! for rotors): `W_SS·f_S = −v_free,S/h − W_S,¬S·f_¬S`. The joint whose holding torque most
//! exceeds its breakaway is released (it slides in the direction it is pushed, under kinetic
//! friction) and the rest are solved again, at most `n` times. A held coordinate's velocity is
//! set to exactly zero, so a joint below breakaway neither creeps nor chatters.
//!
//! **Brakes** act where the friction does. An engaged brake adds `brake_torque` to both the
//! breakaway and the kinetic level. Brakes release on [`Plant::set_brakes`] or, when
//! [`PlantConfig::brake_release_threshold`] is set, on the first command whose magnitude
//! exceeds it (per joint); a gravity-loaded limb then falls until the servo catches it.
//!
//! **Backlash** of total width `b` separates the rotor (position `θ`, link-side units = motor
//! angle / G) from the link `q`. With `δ = θ − q`, the gear teeth touch when `|δ| > b/2` and
//! then transmit `τ_t = k·(δ ∓ b/2) + c·(θ̇ − q̇)`, never pulling (`τ_t·δ ≥ 0`, else 0). The
//! contact's stiffness follows the inertias it couples: `k = ω_c²·m_r`, `c = 2ζ·ω_c·m_r`,
//! `m_r = 1/(1/J_a + (M⁻¹)_ii)`, with `ω_c = 2π·backlash_frequency` (200 Hz, ζ = 1 by default),
//! so a load torque compresses the teeth by `a/ω_c²` (tens of µrad: 22 µrad for the PUMA
//! upper arm held against gravity) and the sub-step resolves
//! the contact: `ω_c·h = 0.25` at the default 5 sub-steps per millisecond. [`Plant::new`]
//! refuses a contact the sub-step cannot integrate: semi-implicit Euler is stable while
//! `(ω_c·h)² + 4ζ·ω_c·h < 4` and `ζ·ω_c·h < 1`, and half of each margin is asked (at 1 kHz and 5
//! sub-steps: up to 357 Hz at ζ = 1, 1.12 kHz at ζ = 0; 1 kHz at ζ = 1 once diverged to 1e300 in 20 ticks). The rotor obeys
//! `J_a·θ̈ = τ_drive − B·G²·θ̇ + f − τ_t`; the link gets `τ_t`.
//!
//! **End stops** at each joint's range `[q_min, q_max]` (the arm's `min_position`,
//! `max_position`; an infinite end has none), on the link coordinate `q` (behind the backlash
//! where there is some, not the rotor). Past an end the link feels a spring and a damper that
//! push it back, `τ_s = −k·(q − q_max) − c·q̇` kept `≤ 0` at the upper end and
//! `τ_s = −k·(q − q_min) − c·q̇` kept `≥ 0` at the lower one (the damper never pulls the joint
//! into its stop), and nothing within the range: no term is added there, so a run that stays
//! within its ranges is bit for bit the run without end stops. Like the gear contact the stop
//! follows the inertia it stops: `k = ω_s²·m`, `c = 2ζ_s·ω_s·m`, `m = 1/(M⁻¹)_ii` (the joint's
//! inertia with the other joints free, from the period's `M`, its rotor included where it has
//! no backlash), `ω_s = 2π·end_stop_frequency` (50 Hz, ζ_s = 1 by default). A torque `τ`
//! pressing a joint into its stop holds it `τ/k` past the end; a joint arriving at speed `v`
//! goes at most `v/ω_s` past it (the stop takes `½·m·v²` of the kinetic energy at most;
//! semi-implicit Euler adds up to `1/√(1 − (ω_s·h/2)²) − 1`, 1.3 % at 50 Hz and 1 ms, and the
//! default critical damping keeps it within 0.4 of the bound) and comes back out at 6 to 16 %
//! of `v` at 1 ms (e⁻² = 13.5 % for the continuous contact). A joint reset past its range is
//! pushed back as by a spring compressed that far. `τ_s`
//! enters the link's force sum with the held bias and the drive, before the free velocities and
//! the dry-friction solve, so a joint pressed into its stop comes to rest there and is held by
//! its stiction rather than chattering. [`Plant::new`] refuses a stop the sub-step `h` (`dt /
//! substeps`, or `dt / backlash_substeps` when a joint has backlash) cannot integrate, by the
//! gear contact's test: `(ω_s·h)² + 4ζ_s·ω_s·h ≤ 2` and `ζ_s·ω_s·h ≤ 0.5`, half of the
//! semi-implicit Euler recursion's margins, which also covers two coupled joints in their stops
//! at once (their fastest mode has `ω² ≤ (1 + |ρ|)·ω_s²`, `ρ` the joints' correlation in
//! `M⁻¹`): up to 71 Hz at ζ_s = 1 with one sub-step of 1 ms; the default 50 Hz up to dt =
//! 1.43 ms at one sub-step. The stop's spring energy is left out of
//! [`Plant::mechanical_energy`].
//!
//! **Payload**: a rigid body at the flange (mass, centre of mass, inertia), changed or dropped
//! mid-run with [`Plant::set_payload`]/[`Plant::drop_payload`].
//!
//! **Medium**: [`WaterTank`], see its doc. The drag is linearised once per period into a
//! joint-space damping matrix `D = Σ c_k·J_kᵀJ_k` (with `J_k` the point Jacobian of each
//! sample point inside the tank, columns `a_j × (p − o_j)` for revolute joints, `a_j` for
//! prismatic); the drag torque `−D·q̇` at the period's start is then held over its sub-steps,
//! like the rigid-body bias (explicit at the period: stable while `D·dt` stays well below the
//! inertia). Each step checks `dt·λ_max(M⁻¹D) ≤ 1.5` (explicit Euler is stable below 2) and refuses a drag past it
//! ([`SimError::DragTooStiff`]; a linear drag of 300 N·s/m on the VIC-ARM's light wrist already
//! grew its speeds to 1.8e3 rad/s), as does [`Plant::set_medium`] at the state it is set in. No
//! buoyancy, no added mass.
//!
//! **Sensors** on the drive shaft ([`SensorSide::Motor`], as on the PUMA and the paper's arm:
//! they see the rotor, not the link, through the backlash) or on the link: an incremental
//! encoder of `encoder_counts` counts per shaft revolution (the motor shaft turns `G` times per
//! joint turn), read as `floor(angle·counts/2π)·2π/counts`; a tachometer reading
//! `ω + σ·N(0,1)` with `σ = max(noise_floor, velocity_noise·|ω|)` (0.2 = the paper's 20 %);
//! and a delay of whole periods, at most [`MAX_DELAY_TICKS`], through a fixed ring buffer.
//!
//! **Integration**: semi-implicit (symplectic) Euler at the sub-step `h = dt/substeps`:
//! velocities first, from the forces at the start of the sub-step, then positions from the new
//! velocities. Sub-steps: `substeps` (1 by default) without backlash, `backlash_substeps` (5)
//! when any joint has backlash; at most [`MAX_SUBSTEPS`]. The rigid-body terms are held over
//! the period, so sub-steps refine the drive, friction, gear contact and end stops, not the
//! rigid body.
//! Energy bound, measured (`tests/sim_physics.rs`) on the frictionless PUMA 560 swinging from
//! rest at q = (0, 0.3, −0.5, 0.4, 0.3, 0.2) rad under gravity for 10 s at dt = 1 ms (the
//! upper arm falls through more than a radian): the mechanical energy stays within a band of
//! 1.08 J, 1.5 % of the upper arm's m·g·l = 73.7 J, with the rigid body alone (its very light
//! wrist is the hardest case; the test asserts 3 %), and 0.22 J (0.3 %, asserted 0.7 %) with
//! the rotor inertias; the error shrinks roughly in proportion to dt (0.25 J at 0.25 ms), and
//! after 10 s the energy is back within 0.45 J (rigid body) and 0.07 J (with rotors) of its
//! start: an oscillating error, not a steady drift, over that run. Holding the rigid-body
//! terms over 4 sub-steps roughly doubles it (2.5 J), which matters only for a frictionless
//! arm with backlash.
//!
//! **Not modelled**: motor electrical dynamics (the current follows the command within the
//! period), gear-train compliance other than the backlash contact, the rotor's gyroscopic
//! coupling with the links, buoyancy and added mass of the water, heating.
//!
//! **Errors**: a command of the wrong length or with a non-finite entry, a bad configuration, or
//! a dynamics failure give a [`SimError`] naming the joint; the state is then left as it was, so
//! it never holds NaN.
//!
//! [`mass_matrix`]: crate::arm::dynamics::mass_matrix
//! [`inverse_dynamics`]: crate::arm::dynamics::inverse_dynamics

// Index loops over the joints read as the equations do, across several arrays at once; and
// `!(x > 0.0)` is meant: it is true for NaN as well.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod friction;
mod medium;
mod plant;
mod rng;

pub use medium::{WaterTank, MAX_DRAG};
pub use plant::{Plant, PlantSnapshot};
pub use rng::NoiseSource;

use crate::MAX_DOF;

/// Longest sensor delay, in control periods.
pub const MAX_DELAY_TICKS: usize = 32;
/// Most sub-steps per control period.
pub const MAX_SUBSTEPS: u32 = 64;

/// Where the position and velocity sensors sit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SensorSide {
    /// On the motor shaft (they see the rotor through the backlash; the encoder's counts are
    /// per motor revolution).
    Motor,
    /// On the joint itself (counts per joint revolution).
    Link,
}

/// What the sensors add to the truth.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorConfig {
    /// Which shaft the sensors read.
    pub side: SensorSide,
    /// Encoder counts per revolution of the shaft it sits on (per 2π m for a prismatic
    /// joint); `None` reads the position exactly.
    pub encoder_counts: Option<u32>,
    /// Tachometer noise as a fraction of the speed (dimensionless; 0.2 = 20 %).
    pub velocity_noise: f64,
    /// Smallest tachometer noise standard deviation, rad/s (m/s).
    pub velocity_noise_floor: f64,
    /// Delay of every reading, in whole control periods (≤ [`MAX_DELAY_TICKS`]).
    pub delay_ticks: usize,
}

impl SensorConfig {
    /// Perfect sensors: exact, noise-free, undelayed, at the link.
    pub fn ideal() -> Self {
        Self {
            side: SensorSide::Link,
            encoder_counts: None,
            velocity_noise: 0.0,
            velocity_noise_floor: 0.0,
            delay_ticks: 0,
        }
    }

    /// The paper's arm: motor-side sensors, a 4000-count encoder (1000 lines, quadrature) and a
    /// tachometer with 20 % noise above a floor of 1e-3 rad/s, read without delay.
    pub fn paper() -> Self {
        Self {
            side: SensorSide::Motor,
            encoder_counts: Some(4000),
            velocity_noise: 0.2,
            velocity_noise_floor: 1e-3,
            delay_ticks: 0,
        }
    }
}

/// The description of how the plant simulates (the arm itself is an
/// [`ArmModel`](crate::arm::ArmModel)), immutable once the plant is built: [`Plant::config`]
/// always returns what [`Plant::new`] was given. Every effect can be turned off.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantConfig {
    /// Control period, s.
    pub dt: f64,
    /// Sub-steps per period when no joint has backlash (1 ..= [`MAX_SUBSTEPS`]).
    pub substeps: u32,
    /// Sub-steps per period when any joint has backlash (1 ..= [`MAX_SUBSTEPS`]).
    pub backlash_substeps: u32,
    /// Current limit: torque saturates at each drive's stall torque, N·m.
    pub current_limit: bool,
    /// Back-EMF: the torque available in the direction of motion falls to zero at the drive's
    /// no-load speed (needs `current_limit`).
    pub back_emf: bool,
    /// Rotor inertia (armature) of the drives.
    pub armature: bool,
    /// Viscous friction of the drives.
    pub viscous: bool,
    /// Coulomb (kinetic) friction of the drives.
    pub coulomb: bool,
    /// Stiction: breakaway above the Coulomb level (off: a joint at rest is held up to the
    /// Coulomb level only).
    pub stiction: bool,
    /// Gear backlash, for the joints whose drive has some (needs `armature`).
    pub backlash: bool,
    /// Natural frequency of the gear-tooth contact, Hz.
    pub backlash_frequency: f64,
    /// Damping ratio of the gear-tooth contact (dimensionless).
    pub backlash_damping_ratio: f64,
    /// End stops: a stiff, damped contact that pushes a joint back into its range
    /// (`min_position ..= max_position` of the arm's joints; an infinite end has none).
    #[serde(default = "default_end_stops")]
    pub end_stops: bool,
    /// Natural frequency of the end-stop contact against the joint's own inertia, Hz. 50 Hz by
    /// default: stiff (a torque `τ` presses a joint `τ/((2π·50)²·m)` into its stop: 0.13 mrad
    /// for the PUMA's base joint at 50 N·m, 0.43 mrad for the VIC-ARM's at 6 N·m) yet stable
    /// with room to spare at one sub-step of 1 ms (`2πf·h = 0.31`; [`Plant::new`] accepts up to
    /// 71 Hz there at ζ = 1, see the module doc), so that an arm without backlash needs no
    /// sub-steps for it; at one sub-step it takes periods up to 1.43 ms.
    #[serde(default = "default_end_stop_frequency")]
    pub end_stop_frequency: f64,
    /// Damping ratio of the end-stop contact (dimensionless; 1, critical, by default).
    #[serde(default = "default_end_stop_damping_ratio")]
    pub end_stop_damping_ratio: f64,
    /// Brakes, for the joints whose drive has some.
    pub brakes: bool,
    /// Whether the brakes are engaged when the plant starts (and after [`Plant::reset`]).
    pub brakes_engaged_at_start: bool,
    /// A joint's brake releases on the first command whose magnitude exceeds this, N·m;
    /// `None`: only [`Plant::set_brakes`] releases them.
    pub brake_release_threshold: Option<f64>,
    /// The medium the plant starts in, if the arm works (partly) in a tank of water. The
    /// medium is part of the plant's state from then on: [`Plant::set_medium`] changes it (the
    /// configuration stays as given) and [`Plant::medium`] says which it is in now.
    pub medium: Option<WaterTank>,
    /// The sensors.
    pub sensors: SensorConfig,
}

impl Default for PlantConfig {
    /// Every effect on, the paper's sensors, 1 ms period, brakes engaged until a command above
    /// 0.5 N·m releases them, no tank.
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 1,
            backlash_substeps: 5,
            current_limit: true,
            back_emf: true,
            armature: true,
            viscous: true,
            coulomb: true,
            stiction: true,
            backlash: true,
            backlash_frequency: 200.0,
            backlash_damping_ratio: 1.0,
            end_stops: default_end_stops(),
            end_stop_frequency: default_end_stop_frequency(),
            end_stop_damping_ratio: default_end_stop_damping_ratio(),
            brakes: true,
            brakes_engaged_at_start: true,
            brake_release_threshold: Some(0.5),
            medium: None,
            sensors: SensorConfig::paper(),
        }
    }
}

// The end stops' defaults, also for a configuration serialised before they existed.
fn default_end_stops() -> bool {
    true
}
fn default_end_stop_frequency() -> f64 {
    50.0
}
fn default_end_stop_damping_ratio() -> f64 {
    1.0
}

impl PlantConfig {
    /// Rigid-body dynamics alone: no drive effects, friction, backlash, end stops, brakes,
    /// medium, and perfect sensors; 1 ms period.
    pub fn rigid_body() -> Self {
        Self {
            current_limit: false,
            back_emf: false,
            armature: false,
            viscous: false,
            coulomb: false,
            stiction: false,
            backlash: false,
            end_stops: false,
            brakes: false,
            brakes_engaged_at_start: false,
            brake_release_threshold: None,
            sensors: SensorConfig::ideal(),
            ..Self::default()
        }
    }

    /// This configuration with the drives' friction on or off as a whole: viscous and Coulomb
    /// friction together (stiction, a level above Coulomb, acts only while Coulomb is on).
    pub fn with_friction(self, on: bool) -> Self {
        Self {
            viscous: on,
            coulomb: on,
            ..self
        }
    }

    /// This configuration with the drives' limits on or off as a whole: the current limit and
    /// back-EMF together (back-EMF needs the current limit).
    pub fn with_drive_limits(self, on: bool) -> Self {
        Self {
            current_limit: on,
            back_emf: on,
            ..self
        }
    }
}

/// The true state of the plant (what no controller sees directly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Number of joints; entries past it are zero.
    pub dof: usize,
    /// Simulated time since the start, s.
    pub time: f64,
    /// Joint (link) positions, rad (m).
    pub position: [f64; MAX_DOF],
    /// Joint (link) velocities, rad/s (m/s).
    pub velocity: [f64; MAX_DOF],
    /// Rotor positions in joint units (motor angle / gear ratio), rad; equal to `position` for
    /// joints without backlash.
    pub motor_position: [f64; MAX_DOF],
    /// Rotor velocities in joint units, rad/s; equal to `velocity` without backlash.
    pub motor_velocity: [f64; MAX_DOF],
    /// Torque the drives delivered over the last sub-step, after current and back-EMF limits,
    /// N·m (N).
    pub drive_torque: [f64; MAX_DOF],
    /// Motor current over the last sub-step, A.
    pub current: [f64; MAX_DOF],
    /// Torque the gear teeth transmit from rotor to link over the last sub-step, N·m: zero
    /// while the rotor is inside its backlash gap, and always zero (not tracked) for joints
    /// without backlash.
    pub gear_torque: [f64; MAX_DOF],
    /// Torque the end stop exerts on the link over the last sub-step, N·m (N): zero while the
    /// joint is within its range (and always with `end_stops` off), negative at the upper stop,
    /// positive at the lower one.
    pub stop_torque: [f64; MAX_DOF],
    /// Whether each joint's brake is engaged.
    pub brake_engaged: [bool; MAX_DOF],
    /// Whether each joint's drive shaft is held by stiction or its brake.
    pub stuck: [bool; MAX_DOF],
}

/// Why the plant refused a call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A vector had the wrong number of entries.
    #[error("{what} has {got} entries, the arm has {expected} joints")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Joints of the arm.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A command or state entry is NaN or infinite.
    #[error("joint {joint}: {quantity} is {value}, not a finite number")]
    NotFinite {
        /// Joint index (0-based).
        joint: usize,
        /// Which argument.
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// A configuration value is out of range.
    #[error(transparent)]
    InvalidConfig(#[from] crate::InvalidSetting),
    /// A joint index past the arm's joints.
    #[error("joint {joint} does not exist: the arm has {dof} joints")]
    NoSuchJoint {
        /// The index given.
        joint: usize,
        /// Joints of the arm.
        dof: usize,
    },
    /// The arm model (or a payload) is invalid.
    #[error(transparent)]
    Model(#[from] crate::arm::ModelError),
    /// The kinematics failed (a non-finite position).
    #[error("kinematics: {0}")]
    Kinematics(#[from] crate::arm::KinematicsError),
    /// The rigid-body dynamics failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] crate::arm::dynamics::DynamicsError),
    /// The inertia the plant integrates (links, payload and the rotors not behind backlash)
    /// is not positive definite at this pose: the joint named has no inertia of its own left
    /// once the joints before it are accounted for (none at all, or, to rounding, only what
    /// moves with an earlier joint), so no finite torque accelerates it uniquely.
    #[error("the inertia matrix is not positive definite at joint {joint}")]
    SingularInertia {
        /// The joint (0-based) whose pivot of the Cholesky factorisation failed.
        joint: usize,
    },
    /// [`Plant::restore`] was given a snapshot of another plant: one of a different arm (its
    /// joints, links, drives or ranges), a different configuration, or another joint count.
    #[error("the snapshot is of another plant ({reason}); nothing was restored")]
    ForeignSnapshot {
        /// What differs.
        reason: &'static str,
    },
    /// The water's drag on the arm is too strong to be held over one period at this state
    /// (`dt·λ_max(M⁻¹D)` above 1.5: explicit damping that would overshoot and grow); the step
    /// was not taken. A smaller drag, or a shorter period, integrates it.
    #[error("joint {joint}: the water's drag is too strong to hold over a period (dt·λ_max(M⁻¹D) = {ratio:?}, at most 1.5)")]
    DragTooStiff {
        /// The joint that moves most in the fastest-damped mode.
        joint: usize,
        /// `dt·λ_max(M⁻¹D)` (dimensionless).
        ratio: f64,
    },
    /// The step produced a non-finite state (it was not applied).
    #[error("joint {joint}: the step made its {quantity} non-finite at t = {time} s; the state was kept")]
    Diverged {
        /// Joint index.
        joint: usize,
        /// Which quantity.
        quantity: &'static str,
        /// Plant time at the start of the failed step, s.
        time: f64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merged_switches_set_their_flags_together_and_nothing_else() {
        let all = PlantConfig::default();
        let off = all.with_friction(false);
        assert!(!off.viscous && !off.coulomb);
        assert_eq!(
            PlantConfig {
                viscous: true,
                coulomb: true,
                ..off
            },
            all
        );
        assert_eq!(off.with_friction(true), all);
        let off = all.with_drive_limits(false);
        assert!(!off.current_limit && !off.back_emf);
        assert_eq!(
            PlantConfig {
                current_limit: true,
                back_emf: true,
                ..off
            },
            all
        );
        let rigid = PlantConfig::rigid_body();
        assert_eq!(
            rigid.with_friction(true),
            PlantConfig {
                viscous: true,
                coulomb: true,
                ..rigid
            }
        );
    }
}
