//! One control period: the period's held terms, the sub-steps, the sensors' sample.

use super::*;

/// What [`Plant::period_terms`] works out once per period and every [`Plant::sub_step`] reads
/// (with `M⁻¹` and `W`, which stay in the plant's scratch space).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PeriodTerms {
    /// Efforts held over the period: minus the rigid-body bias, minus the drag at the period's
    /// start velocity, N·m (N).
    pub(super) held: [f64; MAX_DOF],
    /// Dry-friction levels of each friction coordinate, its engaged brake included.
    pub(super) dry: [DryFriction; MAX_DOF],
    /// Gear-contact stiffness of each joint with backlash, N·m/rad.
    pub(super) k_contact: [f64; MAX_DOF],
    /// Gear-contact damping of each joint with backlash, N·m·s/rad.
    pub(super) c_contact: [f64; MAX_DOF],
    /// End-stop stiffness of each joint with a stop, N·m/rad (N/m).
    pub(super) k_stop: [f64; MAX_DOF],
    /// End-stop damping of each joint with a stop, N·m·s/rad (N·s/m).
    pub(super) c_stop: [f64; MAX_DOF],
    /// Whether the friction coordinates are coupled and solved together.
    pub(super) coupled: bool,
    /// Whether any joint-side coordinate has dry friction (its torque then reaches the links
    /// through `M⁻¹`).
    pub(super) any_joint_friction: bool,
    /// Sub-steps this period.
    pub(super) substeps: u32,
    /// The sub-step, s.
    pub(super) h: f64,
}

/// Per-joint work arrays of the sub-steps, kept over the period (every entry a sub-step reads
/// it has written first).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SubStepWork {
    pub(super) r_link: [f64; MAX_DOF],
    pub(super) r_motor: [f64; MAX_DOF],
    pub(super) v_free: [f64; MAX_DOF],
    pub(super) vc: [f64; MAX_DOF],
    pub(super) vfc: [f64; MAX_DOF],
    pub(super) f: [f64; MAX_DOF],
}

/// The torque a drive delivers for command `cmd` (N·m) while its shaft turns at `w` (rad/s).
#[inline]
pub(super) fn drive_torque(j: &JointConst, cmd: f64, w: f64) -> f64 {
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
    pub(super) fn period_terms(
        &mut self,
        torque: &[f64],
        s: &mut PlantState,
    ) -> Result<(), SimError> {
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
    pub(super) fn sub_step(&mut self, torque: &[f64], s: &mut PlantState) {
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
    pub(super) fn finish(&mut self, s: &mut PlantState) -> Result<(), SimError> {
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
    pub(super) fn sample_into(&mut self, slot: usize) {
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
