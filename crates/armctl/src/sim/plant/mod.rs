//! The plant itself: construction, state, payload, brakes and medium. The period's
//! integration is in `step`, the configuration's checks in `checks`, snapshots in `snapshot`.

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

mod checks;
mod snapshot;
mod step;
#[cfg(test)]
mod tests;

use checks::{contact_keeps_half_margin, drag_stable, invalid, validate_config};
use snapshot::identity;
pub use snapshot::PlantSnapshot;
use step::{PeriodTerms, SubStepWork};
