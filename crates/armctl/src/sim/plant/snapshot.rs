//! What a plant's run changes, taken and put back whole, and which plants it fits.

use super::*;

/// Everything that changes while a [`Plant`] runs, taken by [`Plant::snapshot`] and put back by
/// [`Plant::restore`]: the true state (link and rotor positions and velocities, drive torques
/// and currents, gear and end-stop torques, brake states, stuck flags, time), the sensors'
/// delay ring and the noise generator's state, the payload and the medium. With it several
/// controllers can be run from the identical state, and a run replayed bit for bit. `Copy`, no
/// heap data (about 8 kB); it can only be restored into a plant of the same arm and
/// configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantSnapshot {
    pub(super) state: PlantState,
    pub(super) payload: Payload,
    pub(super) medium: Option<WaterTank>,
    pub(super) rng: NoiseSource,
    pub(super) ring: [Measurement; RING],
    pub(super) ring_head: usize,
    pub(super) identity: u64,
}

impl PlantSnapshot {
    /// The true state at the time the snapshot was taken.
    pub fn state(&self) -> &PlantState {
        &self.state
    }
}

/// FNV-1a over 64-bit words: the digest behind [`Plant`]'s identity.
pub(super) struct Digest(u64);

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
pub(super) fn identity(model: &ArmModel, config: &PlantConfig) -> u64 {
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
