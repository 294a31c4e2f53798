//! The plant itself: construction, one control period, sensors.

use super::friction::{self, DryFriction};
use super::medium::{drag_matrix, WaterTank};
use super::rng::NoiseSource;
use super::{PlantConfig, PlantState, SensorSide, SimError, MAX_DELAY_TICKS, MAX_SUBSTEPS};
use crate::arm::dynamics::{mass_matrix, mass_matrix_and_bias_from, ChainConst};
use crate::arm::kinematics::link_poses;
use crate::arm::{ArmModel, ModelError, Payload};
use crate::linalg::{cholesky, cholesky_inverse, ix, Mat};
use crate::signals::{JointVector, Measurement};
use crate::MAX_DOF;
use nalgebra::{Isometry3, Point3};

const RING: usize = MAX_DELAY_TICKS + 1;

/// Per-joint constants derived once from the model and the configuration.
#[derive(Debug, Clone, Copy, Default)]
struct JointConst {
    /// The joint has backlash (a separate rotor coordinate).
    backlash: bool,
    /// Half the backlash gap, rad.
    half_gap: f64,
    /// Rotor inertia at the joint side, kg·m² (0 when armature is off).
    armature: f64,
    /// Stall torque, N·m (infinite when unlimited).
    tau_max: f64,
    /// No-load speed, rad/s (infinite when back-EMF is off).
    no_load_speed: f64,
    /// Viscous coefficient at the joint side, N·m·s/rad.
    viscous: f64,
    /// Dry friction without the brake.
    dry: DryFriction,
    /// Brake torque, N·m (0 when brakes are off).
    brake: f64,
    /// Torque per ampere at the joint side (K_t·G), N·m/A.
    torque_per_amp: f64,
    /// Gear ratio.
    gear: f64,
    /// The end stops on the link coordinate, rad (m): the joint's range with `end_stops` on,
    /// else ∓∞ (as for an end without a stop).
    stop_min: f64,
    stop_max: f64,
}

/// Work space of one step, kept in the plant so that a step neither allocates nor clears
/// kilobytes of stack; every entry a step reads it has written first.
#[derive(Debug, Clone)]
struct Scratch {
    /// What the period's first phase works out for its sub-steps.
    terms: PeriodTerms,
    /// The sub-steps' per-joint work arrays.
    work: SubStepWork,
    factor: Mat,
    factor_inverse: Mat,
    minv: Mat,
    drag: Mat,
    w: Mat,
    friction: Mat,
}

/// The simulated arm. See the [module doc](super) for the equations.
#[derive(Debug, Clone)]
pub struct Plant {
    scratch: Scratch,
    model: ArmModel,
    /// The position-independent parts of `model`'s chain (payload included), for the mass
    /// matrix and bias each period; rebuilt whenever the payload changes.
    chain: ChainConst,
    config: PlantConfig,
    joints: [JointConst; MAX_DOF],
    any_backlash: bool,
    state: PlantState,
    /// The medium the arm is in now (it starts as `config.medium`).
    medium: Option<WaterTank>,
    rng: NoiseSource,
    ring: [Measurement; RING],
    ring_head: usize,
    /// A digest of the arm (without its payload) and the configuration (without the starting
    /// medium): which plants a snapshot may be restored into.
    identity: u64,
}

/// Everything that changes while a [`Plant`] runs, taken by [`Plant::snapshot`] and put back by
/// [`Plant::restore`]: the true state (link and rotor positions and velocities, drive torques
/// and currents, gear and end-stop torques, brake states, stuck flags, time), the sensors'
/// delay ring and the noise generator's state, the payload and the medium. With it several
/// controllers can be run from the identical state, and a run replayed bit for bit. `Copy`, no
/// heap data (about 8 kB); it can only be restored into a plant of the same arm and
/// configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantSnapshot {
    state: PlantState,
    payload: Payload,
    medium: Option<WaterTank>,
    rng: NoiseSource,
    ring: [Measurement; RING],
    ring_head: usize,
    identity: u64,
}

impl PlantSnapshot {
    /// The true state at the time the snapshot was taken.
    pub fn state(&self) -> &PlantState {
        &self.state
    }
}

/// FNV-1a over 64-bit words: the digest behind [`Plant`]'s identity.
struct Digest(u64);

impl Digest {
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn all(&mut self, values: impl IntoIterator<Item = f64>) {
        for v in values {
            self.word(v.to_bits());
        }
    }
}

/// A digest of every number of `model` but its payload and name, and of `config` but its
/// starting medium: two plants with the same digest simulate the same arm the same way.
fn identity(model: &ArmModel, config: &PlantConfig) -> u64 {
    let mut h = Digest(0xcbf2_9ce4_8422_2325);
    h.word(model.dof() as u64);
    let pose = |p: &Isometry3<f64>| {
        let (t, r) = (p.translation.vector, p.rotation.coords);
        [t.x, t.y, t.z, r.x, r.y, r.z, r.w]
    };
    for j in model.joints() {
        h.word(j.kind as u64);
        h.all(pose(&j.placement));
        h.all(j.axis.iter().copied());
        h.all([j.link.mass]);
        h.all(j.link.com.iter().copied());
        h.all(j.link.inertia.iter().copied());
        h.all([j.min_position, j.max_position]);
        let d = &j.drive;
        h.all([
            d.gear_ratio,
            d.rotor_inertia,
            d.viscous,
            d.coulomb_positive,
            d.coulomb_negative,
            d.stiction_positive,
            d.stiction_negative,
            d.torque_constant,
            d.current_limit,
            d.no_load_speed,
            d.brake_torque,
            d.backlash,
        ]);
    }
    h.all(pose(model.flange()));
    h.all(model.gravity().iter().copied());
    let c = PlantConfig {
        medium: None,
        ..*config
    };
    h.all([
        c.dt,
        c.backlash_frequency,
        c.backlash_damping_ratio,
        c.brake_release_threshold.unwrap_or(f64::NAN),
    ]);
    h.all([c.end_stop_frequency, c.end_stop_damping_ratio]);
    let flags = [
        c.current_limit,
        c.back_emf,
        c.armature,
        c.viscous,
        c.coulomb,
        c.stiction,
        c.backlash,
        c.brakes,
        c.brakes_engaged_at_start,
        c.end_stops,
    ];
    h.word(
        flags
            .iter()
            .enumerate()
            .map(|(i, f)| (*f as u64) << i)
            .sum::<u64>()
            | (c.brake_release_threshold.is_some() as u64) << 63,
    );
    h.word(((c.substeps as u64) << 32) | c.backlash_substeps as u64);
    let s = &c.sensors;
    h.word(matches!(s.side, SensorSide::Motor) as u64);
    h.word(s.encoder_counts.map_or(u64::MAX, u64::from));
    h.all([s.velocity_noise, s.velocity_noise_floor]);
    h.word(s.delay_ticks as u64);
    h.0
}

/// What [`Plant::period_terms`] works out once per period and every [`Plant::sub_step`] reads
/// (with `M⁻¹` and `W`, which stay in the plant's scratch space).
#[derive(Debug, Clone, Copy, Default)]
struct PeriodTerms {
    /// Efforts held over the period: minus the rigid-body bias, minus the drag at the period's
    /// start velocity, N·m (N).
    held: [f64; MAX_DOF],
    /// Dry-friction levels of each friction coordinate, its engaged brake included.
    dry: [DryFriction; MAX_DOF],
    /// Gear-contact stiffness of each joint with backlash, N·m/rad.
    k_contact: [f64; MAX_DOF],
    /// Gear-contact damping of each joint with backlash, N·m·s/rad.
    c_contact: [f64; MAX_DOF],
    /// End-stop stiffness of each joint with a stop, N·m/rad (N/m).
    k_stop: [f64; MAX_DOF],
    /// End-stop damping of each joint with a stop, N·m·s/rad (N·s/m).
    c_stop: [f64; MAX_DOF],
    /// Whether the friction coordinates are coupled and solved together.
    coupled: bool,
    /// Whether any joint-side coordinate has dry friction (its torque then reaches the links
    /// through `M⁻¹`).
    any_joint_friction: bool,
    /// Sub-steps this period.
    substeps: u32,
    /// The sub-step, s.
    h: f64,
}

/// Per-joint work arrays of the sub-steps, kept over the period (every entry a sub-step reads
/// it has written first).
#[derive(Debug, Clone, Copy, Default)]
struct SubStepWork {
    r_link: [f64; MAX_DOF],
    r_motor: [f64; MAX_DOF],
    v_free: [f64; MAX_DOF],
    vc: [f64; MAX_DOF],
    vfc: [f64; MAX_DOF],
    f: [f64; MAX_DOF],
}

fn invalid(
    joint: Option<usize>,
    quantity: &'static str,
    value: f64,
    reason: &'static str,
) -> SimError {
    SimError::InvalidConfig(crate::InvalidSetting {
        joint,
        quantity,
        value,
        reason,
    })
}

fn validate_config(c: &PlantConfig) -> Result<(), SimError> {
    if !(c.dt.is_finite() && c.dt > 0.0) {
        return Err(invalid(None, "dt", c.dt, "must be finite and positive"));
    }
    for (q, v) in [
        ("substeps", c.substeps),
        ("backlash_substeps", c.backlash_substeps),
    ] {
        if v == 0 || v > MAX_SUBSTEPS {
            return Err(invalid(
                None,
                q,
                v as f64,
                "must be between 1 and MAX_SUBSTEPS",
            ));
        }
    }
    if !(c.backlash_frequency.is_finite() && c.backlash_frequency > 0.0) {
        return Err(invalid(
            None,
            "backlash_frequency",
            c.backlash_frequency,
            "must be finite and positive",
        ));
    }
    if !(c.backlash_damping_ratio.is_finite() && c.backlash_damping_ratio >= 0.0) {
        return Err(invalid(
            None,
            "backlash_damping_ratio",
            c.backlash_damping_ratio,
            "must be finite and non-negative",
        ));
    }
    if !(c.end_stop_frequency.is_finite() && c.end_stop_frequency > 0.0) {
        return Err(invalid(
            None,
            "end_stop_frequency",
            c.end_stop_frequency,
            "must be finite and positive",
        ));
    }
    if !(c.end_stop_damping_ratio.is_finite() && c.end_stop_damping_ratio >= 0.0) {
        return Err(invalid(
            None,
            "end_stop_damping_ratio",
            c.end_stop_damping_ratio,
            "must be finite and non-negative",
        ));
    }
    if let Some(t) = c.brake_release_threshold {
        if !(t.is_finite() && t >= 0.0) {
            return Err(invalid(
                None,
                "brake_release_threshold",
                t,
                "must be finite and non-negative",
            ));
        }
    }
    if let Some(tank) = &c.medium {
        tank.validate()
            .map_err(|(q, v, r)| invalid(None, q, v, r))?;
    }
    let s = &c.sensors;
    if !(s.velocity_noise.is_finite() && s.velocity_noise >= 0.0) {
        return Err(invalid(
            None,
            "velocity_noise",
            s.velocity_noise,
            "must be finite and non-negative",
        ));
    }
    if !(s.velocity_noise_floor.is_finite() && s.velocity_noise_floor >= 0.0) {
        return Err(invalid(
            None,
            "velocity_noise_floor",
            s.velocity_noise_floor,
            "must be finite and non-negative",
        ));
    }
    if s.encoder_counts == Some(0) {
        return Err(invalid(
            None,
            "encoder_counts",
            0.0,
            "must be positive (None for an exact reading)",
        ));
    }
    if s.delay_ticks > MAX_DELAY_TICKS {
        return Err(invalid(
            None,
            "delay_ticks",
            s.delay_ticks as f64,
            "must not exceed MAX_DELAY_TICKS",
        ));
    }
    Ok(())
}

/// Whether the water's drag `D` (N·m·s/rad), held explicitly over the period `dt` (s) against
/// the inertia whose inverse is `minv`, is stable. Held over the period, the drag is an explicit
/// Euler step of `q̈ = −M⁻¹D·q̇`, stable while `dt·λ_max(M⁻¹D) < 2` (`M⁻¹D` is similar to a
/// symmetric semi-definite matrix: its eigenvalues are real and non-negative); half a margin is
/// asked, `dt·λ_max ≤ 1.5`. Cheap first: the trace bounds `λ_max` from above; only past it is
/// `λ_max` found by power iteration. Past the bound the held drag overshoots and the velocities
/// grow tick on tick (a linear drag of 300 N·s/m on the VIC-ARM reached 1.8e3 rad/s; 3.3e5
/// N·s/m made the dynamics NaN on the first step): refused, naming the joint that moves most in
/// the fastest mode.
fn drag_stable(minv: &Mat, drag: &Mat, n: usize, dt: f64) -> Result<(), SimError> {
    const LIMIT: f64 = 1.5;
    let mut a = [0.0; MAX_DOF * MAX_DOF];
    let mut trace = 0.0;
    for i in 0..n {
        for j in 0..n {
            let mut p = 0.0;
            for k in 0..n {
                p += minv[ix(i, k)] * drag[ix(k, j)];
            }
            a[i * MAX_DOF + j] = p;
        }
        trace += a[i * MAX_DOF + i];
    }
    if dt * trace <= LIMIT {
        return Ok(());
    }
    // the largest eigenvalue, by power iteration from the all-ones vector
    let mut x = [1.0; MAX_DOF];
    let mut lambda = 0.0;
    for _ in 0..100 {
        let mut y = [0.0; MAX_DOF];
        let mut norm = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                y[i] += a[i * MAX_DOF + j] * x[j];
            }
            norm = norm.max(y[i].abs());
        }
        if !(norm > 0.0) || !norm.is_finite() {
            lambda = norm;
            break;
        }
        for i in 0..n {
            x[i] = y[i] / norm;
        }
        lambda = norm;
    }
    let ratio = dt * lambda;
    if !(ratio <= LIMIT) {
        let joint = (0..n)
            .max_by(|&p, &q| x[p].abs().total_cmp(&x[q].abs()))
            .unwrap_or(0);
        return Err(SimError::DragTooStiff { joint, ratio });
    }
    Ok(())
}

/// Whether a contact of natural frequency `ω` and damping ratio `zeta`, integrated by
/// semi-implicit Euler at the sub-step `h` (`wh = ω·h`), keeps half of each stability margin.
/// The recursion of `ẍ = −ω²x − 2ζω·ẋ` (velocity first, then position) has the characteristic
/// polynomial `λ² − (2 − a − b)·λ + (1 − b)`, `a = (ωh)²`, `b = 2ζωh`; by Jury's test it is
/// stable while `a + 2b < 4` and `b < 2`, i.e. `(ωh)² + 4ζωh < 4` and `ζωh < 1`; asked here:
/// within 2 and 0.5. The margin covers a contact whose mode is stiffer than its own `ω`: the
/// gear contact's link share, or two coupled joints in their stops at once (both terms scale by
/// at most 2).
fn contact_keeps_half_margin(wh: f64, zeta: f64) -> bool {
    wh * wh + 4.0 * zeta * wh <= 2.0 && zeta * wh <= 0.5
}

/// The torque a drive delivers for command `cmd` (N·m) while its shaft turns at `w` (rad/s).
#[inline]
fn drive_torque(j: &JointConst, cmd: f64, w: f64) -> f64 {
    if !j.tau_max.is_finite() {
        return cmd;
    }
    let mut hi = j.tau_max;
    let mut lo = -j.tau_max;
    if j.no_load_speed.is_finite() {
        let avail = j.tau_max * (1.0 - w.abs() / j.no_load_speed).max(0.0);
        if w > 0.0 {
            hi = avail;
        } else if w < 0.0 {
            lo = -avail;
        }
    }
    cmd.clamp(lo, hi)
}

impl Plant {
    /// A plant simulating `model` as `config` says, at rest at the zero position (clamped into
    /// the joint ranges), brakes as `config.brakes_engaged_at_start`. `seed` fixes the sensor
    /// noise.
    pub fn new(model: ArmModel, config: PlantConfig, seed: u64) -> Result<Self, SimError> {
        model.validate()?;
        validate_config(&config)?;
        if config.back_emf && !config.current_limit {
            return Err(invalid(
                None,
                "back_emf",
                1.0,
                "back-EMF needs the current limit on",
            ));
        }
        let n = model.dof();
        let mut joints = [JointConst::default(); MAX_DOF];
        let mut any_backlash = false;
        for (i, jm) in model.joints().iter().enumerate() {
            let d = &jm.drive;
            let backlash = config.backlash && d.backlash > 0.0;
            if backlash && !(config.armature && d.rotor_inertia > 0.0) {
                return Err(invalid(
                    Some(i),
                    "rotor_inertia",
                    d.rotor_inertia,
                    "backlash needs a rotor inertia (and `armature` on)",
                ));
            }
            let kinetic = |pos: bool| {
                if config.coulomb {
                    d.coulomb_link(pos)
                } else {
                    0.0
                }
            };
            let hold = |pos: bool| {
                if config.coulomb && config.stiction {
                    d.stiction_link(pos)
                } else {
                    kinetic(pos)
                }
            };
            joints[i] = JointConst {
                backlash,
                half_gap: 0.5 * d.backlash,
                armature: if config.armature { d.armature() } else { 0.0 },
                tau_max: if config.current_limit {
                    d.max_torque()
                } else {
                    f64::INFINITY
                },
                no_load_speed: if config.back_emf {
                    d.no_load_speed
                } else {
                    f64::INFINITY
                },
                viscous: if config.viscous {
                    d.viscous_link()
                } else {
                    0.0
                },
                dry: DryFriction {
                    kinetic_pos: kinetic(true),
                    kinetic_neg: kinetic(false),
                    hold_pos: hold(true),
                    hold_neg: hold(false),
                },
                brake: if config.brakes { d.brake_torque } else { 0.0 },
                torque_per_amp: d.torque_constant * d.gear_ratio,
                gear: d.gear_ratio,
                stop_min: if config.end_stops {
                    jm.min_position
                } else {
                    f64::NEG_INFINITY
                },
                stop_max: if config.end_stops {
                    jm.max_position
                } else {
                    f64::INFINITY
                },
            };
            any_backlash |= backlash;
        }
        let any_stop = joints[..n]
            .iter()
            .any(|j| j.stop_min.is_finite() || j.stop_max.is_finite());
        if any_stop {
            // the end stops are integrated at the plant's sub-step by semi-implicit Euler, with
            // the same test as the gear contact (see `contact_keeps_half_margin`); a plant whose
            // joints have no finite end never feels a stop and is not refused for one
            let h = config.dt
                / if any_backlash {
                    config.backlash_substeps
                } else {
                    config.substeps
                } as f64;
            let wh = std::f64::consts::TAU * config.end_stop_frequency * h;
            if !contact_keeps_half_margin(wh, config.end_stop_damping_ratio) {
                return Err(invalid(None, "end_stop_frequency", config.end_stop_frequency, "the end-stop contact would not be stable at this sub-step: (2πf·h)² + 4ζ·2πf·h must stay within 2 and ζ·2πf·h within 0.5, h = dt / substeps (dt / backlash_substeps when a joint has backlash); lower end_stop_frequency or end_stop_damping_ratio, raise the sub-steps, or turn end_stops off"));
            }
        }
        if any_backlash {
            // the gear contact is integrated by semi-implicit Euler at the sub-step h: stable
            // while (ωh)² + 4ζωh < 4 and ζωh < 1 (Jury's test of its two-step recursion);
            // asked to keep half of each margin, so that the link's share of the contact's
            // inertia cannot tip it over
            let h = config.dt / config.backlash_substeps as f64;
            let wh = std::f64::consts::TAU * config.backlash_frequency * h;
            if !contact_keeps_half_margin(wh, config.backlash_damping_ratio) {
                return Err(invalid(None, "backlash_frequency", config.backlash_frequency, "the gear contact would not be stable at this sub-step: (2πf·h)² + 4ζ·2πf·h must stay within 2 and ζ·2πf·h within 0.5, h = dt / backlash_substeps; lower backlash_frequency or backlash_damping_ratio, or raise backlash_substeps"));
            }
        }
        let z = [0.0; MAX_DOF];
        let state = PlantState {
            dof: n,
            time: 0.0,
            position: z,
            velocity: z,
            motor_position: z,
            motor_velocity: z,
            drive_torque: z,
            current: z,
            gear_torque: z,
            stop_torque: z,
            brake_engaged: [false; MAX_DOF],
            stuck: [false; MAX_DOF],
        };
        // `n` is between 1 and MAX_DOF: the model is valid.
        let zero = JointVector::zeros(n).map_err(|_| ModelError::JointCount {
            got: n,
            max: MAX_DOF,
        })?;
        let empty = Measurement {
            time: 0.0,
            position: zero,
            velocity: zero,
        };
        let zm = [0.0; MAX_DOF * MAX_DOF];
        let identity = identity(&model, &config);
        let mut plant = Self {
            scratch: Scratch {
                terms: PeriodTerms::default(),
                work: SubStepWork::default(),
                factor: zm,
                factor_inverse: zm,
                minv: zm,
                drag: zm,
                w: zm,
                friction: zm,
            },
            chain: ChainConst::new(&model),
            model,
            config,
            joints,
            any_backlash,
            state,
            medium: config.medium,
            rng: NoiseSource::new(seed),
            ring: [empty; RING],
            ring_head: 0,
            identity,
        };
        let mut q0 = [0.0; MAX_DOF];
        for (i, j) in plant.model.joints().iter().enumerate() {
            q0[i] = 0.0f64.clamp(j.min_position, j.max_position);
        }
        plant.reset(&q0[..n], &z[..n])?;
        if let Some(tank) = config.medium {
            plant.drag_stable_here(&tank)?;
        }
        Ok(plant)
    }

    /// Put the arm at positions `q` (rad or m) and velocities `qd` (rad/s or m/s), with every
    /// rotor centred in its backlash gap, nothing stuck, brakes as the configuration starts
    /// them, time zero, and the sensor history filled with the reading of this state. A joint
    /// put past its range is not refused: with end stops its stop pushes it back from the first
    /// step, as a spring compressed that far (the PUMA base from 0.1 rad past: 12.6 rad/s).
    pub fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        let n = self.dof();
        for (what, v) in [("q", q), ("qd", qd)] {
            if v.len() != n {
                return Err(SimError::Length {
                    what,
                    expected: n,
                    got: v.len(),
                });
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(SimError::NotFinite {
                    joint: i,
                    quantity: what,
                    value: v[i],
                });
            }
        }
        let s = &mut self.state;
        s.time = 0.0;
        for i in 0..n {
            s.position[i] = q[i];
            s.velocity[i] = qd[i];
            s.motor_position[i] = q[i];
            s.motor_velocity[i] = qd[i];
            s.drive_torque[i] = 0.0;
            s.current[i] = 0.0;
            s.gear_torque[i] = 0.0;
            s.stop_torque[i] = 0.0;
            s.stuck[i] = false;
            s.brake_engaged[i] = self.config.brakes_engaged_at_start && self.joints[i].brake > 0.0;
        }
        self.ring_head = 0;
        self.sample_into(0);
        self.ring = [self.ring[0]; RING];
        Ok(())
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The arm the plant simulates, with the payload it really carries.
    pub fn model(&self) -> &ArmModel {
        &self.model
    }

    /// How the plant simulates.
    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    /// The true state.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// The sensor reading the controller gets now: encoder positions (rad, m) and tachometer
    /// velocities (rad/s, m/s) taken `delay_ticks` periods ago, with the time they were taken
    /// (s, earlier than the plant's time by the delay).
    pub fn measure(&self) -> Measurement {
        let d = self.config.sensors.delay_ticks;
        self.ring[(self.ring_head + RING - d) % RING]
    }

    /// Attach a load at the flange (mass kg, centre of mass m and inertia kg·m² in the flange
    /// frame), replacing any other; the plant feels it from the next step. Refused, and the
    /// old load kept, when it is not physical or when the arm's inertia with it is not
    /// positive definite at the present pose ([`SimError::SingularInertia`]: a load so far
    /// out, or so heavy, that the next step could not be integrated).
    pub fn set_payload(&mut self, payload: Payload) -> Result<(), SimError> {
        let old = *self.model.payload();
        self.model.set_payload(payload)?;
        self.chain = ChainConst::new(&self.model);
        if let Err(e) = self.factor_here() {
            self.model.set_payload(old)?;
            self.chain = ChainConst::new(&self.model);
            return Err(e);
        }
        Ok(())
    }

    /// Whether the inertia the plant integrates (links, payload, the rotors not behind
    /// backlash) factors at the present pose, as the next step will need.
    fn factor_here(&mut self) -> Result<(), SimError> {
        let n = self.dof();
        let s = self.state;
        let l = &mut self.scratch.factor;
        let mut bias = [0.0; MAX_DOF];
        mass_matrix_and_bias_from(
            &self.model,
            &self.chain,
            &s.position[..n],
            &s.velocity[..n],
            &mut l[..],
            MAX_DOF,
            &mut bias[..n],
        )?;
        for r in 0..n {
            if !self.joints[r].backlash {
                l[ix(r, r)] += self.joints[r].armature;
            }
        }
        cholesky(l, n, MAX_DOF).map_err(|e| SimError::SingularInertia { joint: e.pivot })
    }

    /// Let go of the load at the flange.
    pub fn drop_payload(&mut self) {
        self.model.clear_payload();
        self.chain = ChainConst::new(&self.model);
    }

    /// Engage or release every brake (joints without a brake are unaffected).
    pub fn set_brakes(&mut self, engaged: bool) {
        for i in 0..self.dof() {
            self.state.brake_engaged[i] = engaged && self.joints[i].brake > 0.0;
        }
    }

    /// Engage or release one joint's brake.
    pub fn set_brake(&mut self, joint: usize, engaged: bool) -> Result<(), SimError> {
        if joint >= self.dof() {
            return Err(SimError::NoSuchJoint {
                joint,
                dof: self.dof(),
            });
        }
        self.state.brake_engaged[joint] = engaged && self.joints[joint].brake > 0.0;
        Ok(())
    }

    /// Put the arm into a tank of water, or take it out (`None`), from the next step on. The
    /// medium is part of the plant's state (the configuration keeps the one it started in).
    /// Refused, and the medium kept, when a number is out of range or its drag at the present
    /// state could not be held over a period ([`SimError::DragTooStiff`]); each step checks the
    /// same, as the arm moves deeper in or faster.
    pub fn set_medium(&mut self, medium: Option<WaterTank>) -> Result<(), SimError> {
        if let Some(t) = &medium {
            t.validate().map_err(|(q, v, r)| invalid(None, q, v, r))?;
            self.drag_stable_here(t)?;
        }
        self.medium = medium;
        Ok(())
    }

    /// Whether `tank`'s drag at the present state can be held over a period
    /// ([`SimError::DragTooStiff`] if not): the check each step makes, made when the tank is
    /// set, so that a tank too viscous for the arm is refused before a run.
    fn drag_stable_here(&mut self, tank: &WaterTank) -> Result<(), SimError> {
        let n = self.dof();
        let s = self.state;
        self.factor_here()?;
        let Scratch {
            factor: l,
            factor_inverse: li,
            minv,
            drag,
            ..
        } = &mut self.scratch;
        cholesky_inverse(l, n, minv, li);
        if drag_matrix(&self.model, tank, &s.position[..n], &s.velocity[..n], drag)? > 0 {
            drag_stable(minv, drag, n, self.config.dt)?;
        }
        Ok(())
    }

    /// The medium the arm is in now.
    pub fn medium(&self) -> Option<&WaterTank> {
        self.medium.as_ref()
    }

    /// Everything that changes while the plant runs (see [`PlantSnapshot`]), to put back later
    /// with [`Plant::restore`]. No allocation.
    pub fn snapshot(&self) -> PlantSnapshot {
        PlantSnapshot {
            state: self.state,
            payload: *self.model.payload(),
            medium: self.medium,
            rng: self.rng,
            ring: self.ring,
            ring_head: self.ring_head,
            identity: self.identity,
        }
    }

    /// Put the plant back exactly as it was when `snapshot` was taken: the run that follows is
    /// bit for bit the run that followed then, under the same commands. A snapshot of a plant
    /// of another arm or configuration is refused ([`SimError::ForeignSnapshot`]) and nothing
    /// changes. No allocation.
    pub fn restore(&mut self, snapshot: &PlantSnapshot) -> Result<(), SimError> {
        if snapshot.state.dof != self.dof() {
            return Err(SimError::ForeignSnapshot {
                reason: "another number of joints",
            });
        }
        if snapshot.identity != self.identity {
            return Err(SimError::ForeignSnapshot {
                reason: "another arm, or the same arm configured otherwise",
            });
        }
        if *self.model.payload() != snapshot.payload {
            // Valid: it was this plant's payload when the snapshot was taken.
            self.model.set_payload(snapshot.payload)?;
            self.chain = ChainConst::new(&self.model);
        }
        self.state = snapshot.state;
        self.medium = snapshot.medium;
        self.rng = snapshot.rng;
        self.ring = snapshot.ring;
        self.ring_head = snapshot.ring_head;
        Ok(())
    }

    /// Kinetic energy of links and rotors plus gravitational potential energy of links and
    /// payload (zero at the base frame's origin), J. The backlash contact's spring energy is
    /// left out.
    pub fn mechanical_energy(&self) -> Result<f64, SimError> {
        let n = self.dof();
        let s = &self.state;
        let mut m = [0.0; MAX_DOF * MAX_DOF];
        mass_matrix(&self.model, &s.position[..n], &mut m[..n * n])?;
        let mut e = 0.0;
        for r in 0..n {
            for c in 0..n {
                e += 0.5 * s.velocity[r] * m[r * n + c] * s.velocity[c];
            }
            let j = &self.joints[r];
            let w = if j.backlash {
                s.motor_velocity[r]
            } else {
                s.velocity[r]
            };
            e += 0.5 * j.armature * w * w;
        }
        let mut poses = [Isometry3::identity(); MAX_DOF];
        let flange = link_poses(&self.model, &s.position[..n], &mut poses[..n])?;
        let g = self.model.gravity();
        for (k, jm) in self.model.joints().iter().enumerate() {
            let p = poses[k] * Point3::from(jm.link.com);
            e -= jm.link.mass * g.dot(&p.coords);
        }
        let p = flange * Point3::from(self.model.payload().com);
        e -= self.model.payload().mass * g.dot(&p.coords);
        Ok(e)
    }

    /// Advance one control period `dt` under the torque command `torque` (N·m or N, one per
    /// joint, held over the period). On error the state is unchanged.
    ///
    /// In three named phases, as MuJoCo splits `mj_step` (private functions of the plant):
    /// *period terms* (the command checked, brakes released by it, and everything held over the
    /// period: mass matrix, rigid-body bias, the water's drag, friction levels, gear-contact
    /// and end-stop stiffness), `substeps` × *sub-step* (drives, gear contact, end stops,
    /// friction, semi-implicit Euler), then *finish* (time, the divergence check, the new state kept, sensors read).
    pub fn step(&mut self, torque: &[f64]) -> Result<(), SimError> {
        let mut s = self.state;
        self.period_terms(torque, &mut s)?;
        for _ in 0..self.scratch.terms.substeps {
            self.sub_step(torque, &mut s);
        }
        self.finish(&mut s)
    }

    /// Phase 1 of [`Plant::step`]: check the command (length, finiteness), release the brakes
    /// it exceeds the threshold on (in `s`), and work out what is held over the period at the
    /// state `s` it starts from: `M⁻¹` (into the scratch space), the rigid-body bias and the
    /// water's drag at the period's start velocity (as `held` efforts), each friction
    /// coordinate's dry-friction levels with its brake, the coupling `W` of the friction
    /// coordinates, and the gear contacts' and end stops' stiffness and damping (all into the
    /// scratch space, the last four as its [`PeriodTerms`]).
    #[inline]
    fn period_terms(&mut self, torque: &[f64], s: &mut PlantState) -> Result<(), SimError> {
        let n = self.dof();
        if torque.len() != n {
            return Err(SimError::Length {
                what: "torque command",
                expected: n,
                got: torque.len(),
            });
        }
        if let Some(i) = torque.iter().position(|x| !x.is_finite()) {
            return Err(SimError::NotFinite {
                joint: i,
                quantity: "torque command",
                value: torque[i],
            });
        }
        if let Some(thr) = self.config.brake_release_threshold {
            for i in 0..n {
                if torque[i].abs() > thr {
                    s.brake_engaged[i] = false;
                }
            }
        }

        // Rigid-body terms at the start of the period, held over its sub-steps.
        let Scratch {
            terms: t,
            factor: l,
            factor_inverse: li,
            minv,
            drag,
            w,
            ..
        } = &mut self.scratch;
        let jc = &self.joints;
        let mut bias = [0.0; MAX_DOF];
        // M straight into the factor's place (stride MAX_DOF), then the rotors on its diagonal.
        mass_matrix_and_bias_from(
            &self.model,
            &self.chain,
            &s.position[..n],
            &s.velocity[..n],
            &mut l[..],
            MAX_DOF,
            &mut bias[..n],
        )?;
        for r in 0..n {
            if !jc[r].backlash {
                l[ix(r, r)] += jc[r].armature;
            }
        }
        cholesky(l, n, MAX_DOF).map_err(|e| SimError::SingularInertia { joint: e.pivot })?;
        cholesky_inverse(l, n, minv, li);

        let drag_on = match &self.medium {
            Some(tank) => {
                drag_matrix(&self.model, tank, &s.position[..n], &s.velocity[..n], drag)? > 0
            }
            None => false,
        };
        if drag_on {
            drag_stable(minv, drag, n, self.config.dt)?;
        }

        // Friction coordinates: the joint itself, or its rotor where there is backlash.
        let omega = std::f64::consts::TAU * self.config.backlash_frequency;
        let omega_stop = std::f64::consts::TAU * self.config.end_stop_frequency;
        // Whether the friction coordinates are coupled: two or more joints with dry friction on
        // the joint side (behind backlash every rotor has its own inertia). If not, each is
        // solved alone and only the diagonal of `w` is used.
        t.coupled = (0..n)
            .filter(|&i| {
                !jc[i].backlash
                    && (!jc[i].dry.is_none() || (s.brake_engaged[i] && jc[i].brake > 0.0))
            })
            .count()
            > 1;
        for i in 0..n {
            let j = &jc[i];
            if t.coupled {
                for c in 0..n {
                    w[ix(i, c)] = if !j.backlash && !jc[c].backlash {
                        minv[ix(i, c)]
                    } else {
                        0.0
                    };
                }
            } else {
                w[ix(i, i)] = minv[ix(i, i)];
            }
            if j.backlash {
                w[ix(i, i)] = 1.0 / j.armature;
                let m_r = 1.0 / (1.0 / j.armature + minv[ix(i, i)]);
                t.k_contact[i] = omega * omega * m_r;
                t.c_contact[i] = 2.0 * self.config.backlash_damping_ratio * omega * m_r;
            }
            if j.stop_min.is_finite() || j.stop_max.is_finite() {
                // the link's inertia with the other joints free (its rotor included only where
                // it has no backlash, as `M` here has it)
                let m = 1.0 / minv[ix(i, i)];
                t.k_stop[i] = omega_stop * omega_stop * m;
                t.c_stop[i] = 2.0 * self.config.end_stop_damping_ratio * omega_stop * m;
            }
            t.dry[i] = j.dry;
            if s.brake_engaged[i] {
                t.dry[i].kinetic_pos += j.brake;
                t.dry[i].kinetic_neg += j.brake;
                t.dry[i].hold_pos += j.brake;
                t.dry[i].hold_neg += j.brake;
            }
        }

        // Forces held over the period: rigid-body bias and the water's drag at the period's
        // start velocity.
        for i in 0..n {
            let mut r = -bias[i];
            if drag_on {
                for c in 0..n {
                    r -= drag[ix(i, c)] * s.velocity[c];
                }
            }
            t.held[i] = r;
        }
        t.any_joint_friction = (0..n).any(|i| !jc[i].backlash && !t.dry[i].is_none());
        t.substeps = if self.any_backlash {
            self.config.backlash_substeps
        } else {
            self.config.substeps
        };
        t.h = self.config.dt / t.substeps as f64;
        Ok(())
    }

    /// Phase 2 of [`Plant::step`], run `substeps` times: one semi-implicit Euler step of
    /// `h = dt/substeps` of the state `s` under the command `torque` (already checked) and the
    /// period's terms: drive torques (current limit, back-EMF), gear contact, end stops (past a
    /// joint's range only), the free velocities, dry friction solved at the velocity level, then rotor and link velocities and
    /// positions.
    #[inline]
    fn sub_step(&mut self, torque: &[f64], s: &mut PlantState) {
        let n = self.dof();
        let Scratch {
            terms,
            work,
            minv,
            w,
            friction: fa,
            ..
        } = &mut self.scratch;
        let jc = &self.joints;
        let h = terms.h;
        let SubStepWork {
            r_link,
            r_motor,
            v_free,
            vc,
            vfc,
            f,
        } = work;
        for i in 0..n {
            let j = &jc[i];
            let shaft_w = if j.backlash {
                s.motor_velocity[i]
            } else {
                s.velocity[i]
            };
            let td = drive_torque(j, torque[i], shaft_w);
            s.drive_torque[i] = td;
            s.current[i] = td / j.torque_per_amp;
            let visc = j.viscous * shaft_w;
            let mut rl = terms.held[i];
            if j.backlash {
                let delta = s.motor_position[i] - s.position[i];
                let dv = s.motor_velocity[i] - s.velocity[i];
                let tt = if delta > j.half_gap {
                    (terms.k_contact[i] * (delta - j.half_gap) + terms.c_contact[i] * dv).max(0.0)
                } else if delta < -j.half_gap {
                    (terms.k_contact[i] * (delta + j.half_gap) + terms.c_contact[i] * dv).min(0.0)
                } else {
                    0.0
                };
                rl += tt;
                s.gear_torque[i] = tt;
                r_motor[i] = td - visc - tt;
            } else {
                rl += td - visc;
            }
            // The end stop, on the link, only past the range: within it nothing is added (not
            // even a zero, which would turn a −0.0 sum into +0.0), so those bits are unchanged.
            if s.position[i] > j.stop_max {
                let ts = (-terms.k_stop[i] * (s.position[i] - j.stop_max)
                    - terms.c_stop[i] * s.velocity[i])
                    .min(0.0);
                rl += ts;
                s.stop_torque[i] = ts;
            } else if s.position[i] < j.stop_min {
                let ts = (-terms.k_stop[i] * (s.position[i] - j.stop_min)
                    - terms.c_stop[i] * s.velocity[i])
                    .max(0.0);
                rl += ts;
                s.stop_torque[i] = ts;
            } else {
                s.stop_torque[i] = 0.0;
            }
            r_link[i] = rl;
        }
        for i in 0..n {
            let row = &minv[ix(i, 0)..ix(i, n)];
            let acc: f64 = row.iter().zip(&r_link[..n]).map(|(a, b)| a * b).sum();
            v_free[i] = s.velocity[i] + h * acc;
            let j = &jc[i];
            if j.backlash {
                vc[i] = s.motor_velocity[i];
                vfc[i] = s.motor_velocity[i] + h * r_motor[i] / j.armature;
            } else {
                vc[i] = s.velocity[i];
                vfc[i] = v_free[i];
            }
        }
        if terms.coupled {
            friction::solve(
                n,
                w,
                &vc[..n],
                &vfc[..n],
                &terms.dry[..n],
                h,
                &mut s.stuck[..n],
                &mut f[..n],
                fa,
            );
        } else {
            for i in 0..n {
                f[i] = friction::solve_one(
                    w[ix(i, i)],
                    vc[i],
                    vfc[i],
                    &terms.dry[i],
                    h,
                    &mut s.stuck[i],
                );
            }
        }
        let mut f_link = [0.0; MAX_DOF];
        for i in 0..n {
            let j = &jc[i];
            if j.backlash {
                let wm = if s.stuck[i] {
                    0.0
                } else {
                    vfc[i] + h * f[i] / j.armature
                };
                s.motor_velocity[i] = wm;
                s.motor_position[i] += h * wm;
            } else {
                f_link[i] = f[i];
            }
        }
        for i in 0..n {
            let acc: f64 = if terms.any_joint_friction {
                minv[ix(i, 0)..ix(i, n)]
                    .iter()
                    .zip(&f_link[..n])
                    .map(|(a, b)| a * b)
                    .sum()
            } else {
                0.0
            };
            s.velocity[i] = if s.stuck[i] && !jc[i].backlash {
                0.0
            } else {
                v_free[i] + h * acc
            };
        }
        for i in 0..n {
            s.position[i] += h * s.velocity[i];
            if !jc[i].backlash {
                s.motor_position[i] = s.position[i];
                s.motor_velocity[i] = s.velocity[i];
            }
        }
    }

    /// Phase 3 of [`Plant::step`]: advance the time by `dt`, refuse a state `s` that is not
    /// finite (the plant's state is then left as the period found it), keep it, and read the
    /// sensors on it into the delay ring.
    #[inline]
    fn finish(&mut self, s: &mut PlantState) -> Result<(), SimError> {
        s.time += self.config.dt;
        for i in 0..self.dof() {
            for (what, v) in [
                ("position", s.position[i]),
                ("velocity", s.velocity[i]),
                ("motor position", s.motor_position[i]),
                ("motor velocity", s.motor_velocity[i]),
            ] {
                if !v.is_finite() {
                    return Err(SimError::Diverged {
                        joint: i,
                        quantity: what,
                        time: self.state.time,
                    });
                }
            }
        }
        self.state = *s;
        self.ring_head = (self.ring_head + 1) % RING;
        self.sample_into(self.ring_head);
        Ok(())
    }

    /// Read the sensors on the present state into the delay ring's entry `slot` (draws the
    /// tachometer noise). Every entry of the ring has the arm's joint count; every value of
    /// this one is overwritten.
    fn sample_into(&mut self, slot: usize) {
        let n = self.dof();
        let sc = self.config.sensors;
        let s = &self.state;
        let m = &mut self.ring[slot];
        m.time = s.time;
        for i in 0..n {
            let (p, v, turns) = match sc.side {
                SensorSide::Motor => (
                    s.motor_position[i],
                    s.motor_velocity[i],
                    self.joints[i].gear,
                ),
                SensorSide::Link => (s.position[i], s.velocity[i], 1.0),
            };
            m.position[i] = match sc.encoder_counts {
                Some(counts) => {
                    let per_count = std::f64::consts::TAU / (counts as f64 * turns);
                    (p / per_count).floor() * per_count
                }
                None => p,
            };
            let sigma = sc.velocity_noise_floor.max(sc.velocity_noise * v.abs());
            m.velocity[i] = if sigma > 0.0 {
                v + sigma * self.rng.normal()
            } else {
                v
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::Drive;

    #[test]
    fn drive_torque_saturates_and_falls_with_speed() {
        let j = JointConst {
            tau_max: 10.0,
            no_load_speed: 2.0,
            ..Default::default()
        };
        assert_eq!(drive_torque(&j, 50.0, 0.0), 10.0);
        assert_eq!(drive_torque(&j, -50.0, 0.0), -10.0);
        assert!((drive_torque(&j, 50.0, 1.0) - 5.0).abs() < 1e-12);
        // Against the motion the full stall torque is available.
        assert_eq!(drive_torque(&j, -50.0, 1.0), -10.0);
        assert_eq!(drive_torque(&j, 50.0, 3.0), 0.0);
        let _ = Drive::ideal();
    }

    /// Whether the semi-implicit Euler recursion of `ẍ = −s·ω²x − 2·s·ζω·ẋ` (a contact of `ω`,
    /// `ζ`, its terms scaled by `s`) at `ω·h = wh`, from `x = 1` at rest, has grown a
    /// thousandfold after 5000 steps.
    fn recursion_grows(wh: f64, zeta: f64, s: f64) -> bool {
        let (a, b) = (s * wh * wh, s * 2.0 * zeta * wh);
        let (mut x, mut u) = (1.0f64, 0.0f64); // u = h·ẋ
        for _ in 0..5000 {
            u += -a * x - b * u;
            x += u;
            if !(x.abs() < 1e3) {
                return true;
            }
        }
        false
    }

    #[test]
    fn the_contact_test_follows_the_semi_implicit_euler_recursion() {
        for i in 1..=120 {
            let wh = 0.025 * i as f64;
            for k in 0..=40 {
                let zeta = 0.05 * k as f64;
                // Jury's test of the recursion: stable while (ωh)² + 4ζωh < 4 and ζωh < 1
                let (p, q) = ((wh * wh + 4.0 * zeta * wh) / 4.0, zeta * wh);
                if p < 0.98 && q < 0.98 {
                    assert!(
                        !recursion_grows(wh, zeta, 1.0),
                        "ωh = {wh}, ζ = {zeta}: inside Jury's bound, yet it grew"
                    );
                } else if p > 1.02 || q > 1.02 {
                    assert!(
                        recursion_grows(wh, zeta, 1.0),
                        "ωh = {wh}, ζ = {zeta}: outside Jury's bound, yet it did not grow"
                    );
                }
                // what the plant accepts keeps its margin: stable with both terms doubled (two
                // coupled joints in their stops at once, the gear contact's link share)
                if contact_keeps_half_margin(wh, zeta) {
                    assert!(
                        !recursion_grows(wh, zeta, 2.0),
                        "ωh = {wh}, ζ = {zeta}: accepted, yet unstable with its terms doubled"
                    );
                }
            }
        }
        // the end stop's default (50 Hz, ζ = 1) at one sub-step of 1 ms, up to 71 Hz there
        let wh = |f: f64| std::f64::consts::TAU * f * 1e-3;
        assert!(
            contact_keeps_half_margin(wh(50.0), 1.0) && contact_keeps_half_margin(wh(71.0), 1.0)
        );
        assert!(!contact_keeps_half_margin(wh(72.0), 1.0));
        // the gear contact's default (200 Hz) at its five sub-steps
        assert!(contact_keeps_half_margin(
            std::f64::consts::TAU * 200.0 * 2e-4,
            1.0
        ));
    }
}

/// The built-in plant behind the hardware interface: `read` is [`Plant::measure`], `write` is
/// [`Plant::step`] (one period).
impl crate::signals::Robot for Plant {
    type Error = SimError;
    fn dof(&self) -> usize {
        Plant::dof(self)
    }
    fn read(&mut self) -> Result<Measurement, SimError> {
        Ok(self.measure())
    }
    fn write(&mut self, torque: &[f64]) -> Result<(), SimError> {
        self.step(torque)
    }
    fn brakes_engaged(&self) -> bool {
        self.state.brake_engaged[..Plant::dof(self)]
            .iter()
            .any(|b| *b)
    }
    fn set_brakes(&mut self, engaged: bool) -> Result<(), SimError> {
        Plant::set_brakes(self, engaged);
        Ok(())
    }
    fn missed(&mut self, periods: u32, last: &[f64]) -> Result<(), SimError> {
        for _ in 0..periods {
            self.step(last)?;
        }
        Ok(())
    }
}
