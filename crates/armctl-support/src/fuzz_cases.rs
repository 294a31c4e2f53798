//! One fuzz input of each core target, with its checks: what the cargo-fuzz targets (`fuzz/`)
//! and the stable drivers (the example `fuzz_count`, the test `fuzz_short`) run. Reads its
//! bytes through [`fuzz_input`](crate::fuzz_input). Every case panics on a broken
//! promise and returns a hash of everything it saw, so that a driver can check that the same
//! bytes give the same bits.
//!
//! * [`plan_case`]: a problem of 0 ..= 13 joints, plausible or absurd (NaN, infinities,
//!   subnormals, 1e300), any options, a quarter of them with per-direction limits
//!   (`min_velocity`, `min_acceleration`) → a typed refusal, or a plan checked independently: its
//!   segments, integrated from the start with their accelerations alone, end at the target
//!   (or, relaxed, at the velocity it says), never leave the acceleration limits of either
//!   sign, the velocity limits (unless it says it overspeeds) or the position range; every
//!   sample finite. A
//!   moderate problem (finite, within its limits, unbounded, the illogical allowed) refused is
//!   counted ([`moderate_refusals`]: legal calls refused, typed, so within the contract, but
//!   findings); with 3 joints the const-generic planner gives the same bits.
//! * [`plan_jerk_case`]: the same for the third-order planner: starts with an acceleration,
//!   inside the limits or beyond them (braked first), targets with a velocity and an
//!   acceleration, jerk limits, per-direction limits on a quarter; every plan checked joint by
//!   joint (`jerk_check.rs`), moderate refusals counted ([`moderate_jerk_refusals`]), the
//!   const-generic planner the same bits at 3 joints.
//! * [`controller_case`]: a controller of one of the built-in arms, configured or misconfigured,
//!   driven by random calls: `move_to` (plausible and absurd targets, wrong lengths, final
//!   velocities), `move_to_pose`, `clear_fault`, and runs of `update` fed by a synthetic arm
//!   that follows the reference well or badly (alarms, replans), NaN and infinite readings,
//!   huge ones, stale and reordered ones, times that stop, go back or jump 50 ms. Every
//!   command finite and within the torque limit; every refusal typed and changing nothing;
//!   every accepted move a checked plan that ends at its target.
//! * [`waypoints_case`]: a problem of either order (decoded as the planner targets decode it,
//!   at most 3 joints) through 0–4 waypoints, plausible or absurd, some with fixed velocities,
//!   0 or 1 descent sweeps → a typed refusal, or a plan whose every section is checked as the
//!   single plans are (second order: [`check_plan`]; third: `jerk_check.rs` joint by joint)
//!   from the state the last one ended in, each ending on its waypoint; fixed velocities kept.
//! * [`plant_case`], [`urdf_case`]: the older targets (`fuzz/fuzz_targets/{plant,urdf}.rs`).
// `!(x <= y)` is meant: it is true for NaN as well.
#![allow(
    dead_code,
    clippy::needless_range_loop,
    clippy::neg_cmp_op_on_partial_ord
)]

use crate::fuzz_input::{mutate_text, Bytes};
use crate::jerk_check;
use crate::joint_case;
use armctl::arm::{ArmModel, Payload};
use armctl::control::{
    AlarmAction, ControlError, ControlState, Controller, ControllerConfig, Event, EventKind,
};
use armctl::plan::{
    plan, plan_any_dof, plan_jerk, plan_jerk_any_dof, plan_waypoints, plan_waypoints_jerk,
    AnyDofJerkProblem, AnyDofProblem, AnyDofTrajectory, JerkOptions, JerkProblem,
    JerkWaypointProblem, JerkWaypointTrajectory, PlanError, PlanOptions, Problem, Shape,
    Synchronization, Waypoint, WaypointOptions, WaypointProblem, WaypointTrajectory, MAX_DURATION,
};
use armctl::signals::Measurement;
use armctl::sim::{Plant, PlantConfig};
use armctl::MAX_DOF;
use jerk_check::check_joint;
use std::hash::Hasher;

/// A hasher of bits (FNV-1a), the same on every platform and run.
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

thread_local! {
    static STATS: std::cell::Cell<[u64; 2]> = const { std::cell::Cell::new([0; 2]) };
}

/// Counts an outcome: accepted (a plan, a scenario, a move) or refused (a typed error).
pub fn count(accepted: bool) {
    STATS.with(|s| {
        let mut v = s.get();
        v[usize::from(!accepted)] += 1;
        s.set(v);
    });
}

/// Outcomes counted on this thread so far: (accepted, refused).
pub fn stats() -> (u64, u64) {
    STATS.with(|s| {
        let v = s.get();
        (v[0], v[1])
    })
}

thread_local! {
    static MODERATE: std::cell::RefCell<(u64, Option<String>)> = const { std::cell::RefCell::new((0, None)) };
}

/// Moderate problems (finite, within their limits, unbounded, the illogical allowed, speeds
/// whose squares are normal) the planner refused on this thread, and the first of them.
pub fn moderate_refusals() -> (u64, Option<String>) {
    MODERATE.with(|m| m.borrow().clone())
}

fn hash_f64(h: &mut Fnv, x: f64) {
    h.write_u64(x.to_bits());
}

// ---------------------------------------------------------------------------------------------
// The planner

/// What the first three bytes of a planner input choose (both orders).
struct Header {
    flags: u8,
    /// The joint count: 1 to 7, or 0 or 13 (refused).
    n: usize,
    /// 1 in 8 problems absurd throughout; 1 in 4 bounded; 1 in 4 with per-direction limits.
    absurd: bool,
    bounded: bool,
    per_direction: bool,
}

fn header(b: &mut Bytes) -> Header {
    let flags = b.u8();
    let mode = b.u8();
    // (past the end of the bytes every read is 0: zeros choose the plain paths)
    let n = match b.u8() % 32 {
        30 => 0,
        31 => MAX_DOF + 1,
        k => 1 + k as usize % 7,
    };
    Header {
        flags,
        n,
        absurd: mode & 7 == 7,
        bounded: mode & 0x18 == 0x18,
        per_direction: mode & 0x60 == 0x60,
    }
}

/// The problem and options of one planner input.
pub fn plan_input(b: &mut Bytes) -> (AnyDofProblem, PlanOptions, bool) {
    let Header {
        flags,
        n,
        absurd,
        bounded,
        per_direction,
    } = header(b);
    let mut p = AnyDofProblem::new(n.min(MAX_DOF));
    p.dof = n;
    let (mut vmin, mut amin) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    for j in 0..n.min(MAX_DOF) {
        if absurd {
            p.position[j] = b.f64();
            p.velocity[j] = b.f64();
            p.target_position[j] = b.f64();
            p.target_velocity[j] = b.f64();
            p.max_velocity[j] = b.f64();
            p.max_acceleration[j] = b.f64();
            if bounded {
                p.min_position[j] = b.f64();
                p.max_position[j] = b.f64();
            }
        } else {
            let vm = b.positive_in(1e-3, 10.0);
            p.max_velocity[j] = vm;
            p.max_acceleration[j] = b.positive_in(1e-3, 100.0);
            p.position[j] = b.f64_in(-3.0, 3.0);
            // starts mostly within the limit, sometimes above it (braked first)
            p.velocity[j] = vm * b.f64_in(-1.2, 1.2);
            p.target_position[j] = b.f64_in(-3.0, 3.0);
            p.target_velocity[j] = if b.bool() {
                0.0
            } else {
                vm * b.f64_in(-1.0, 1.0)
            };
            if bounded {
                p.min_position[j] = b.f64_in(-4.0, -3.0);
                p.max_position[j] = b.f64_in(3.0, 4.0);
            }
        }
        // the edges: no displacement, arriving or starting at the speed limit, at rest
        match b.u8() % 16 {
            1 => p.target_position[j] = p.position[j],
            2 => p.target_velocity[j] = p.max_velocity[j],
            3 => p.velocity[j] = -p.max_velocity[j],
            4 => p.velocity[j] = 0.0,
            5 => p.target_velocity[j] = -p.target_velocity[j],
            6 if bounded => p.target_position[j] = p.max_position[j],
            7 if bounded => p.position[j] = p.min_position[j],
            _ => {}
        }
        if per_direction {
            if absurd {
                vmin[j] = b.f64();
                amin[j] = b.f64();
            } else {
                // lower limits drawn apart from the upper ones; the target velocity kept within
                vmin[j] = -b.positive_in(1e-3, 10.0);
                amin[j] = -b.positive_in(1e-3, 100.0);
                if p.target_velocity[j] < vmin[j] {
                    p.target_velocity[j] = vmin[j] * b.f64_in(0.0, 1.0);
                }
                match b.u8() % 8 {
                    1 => p.target_velocity[j] = vmin[j],
                    2 => p.velocity[j] = vmin[j],
                    3 => p.velocity[j] = vmin[j] * 1.3,
                    _ => {}
                }
            }
        } else {
            vmin[j] = -p.max_velocity[j];
            amin[j] = -p.max_acceleration[j];
        }
    }
    if per_direction {
        p.min_velocity = Some(vmin);
        p.min_acceleration = Some(amin);
    }
    let d = PlanOptions::default();
    let options = PlanOptions {
        synchronization: if flags & 1 == 0 {
            Synchronization::Paper
        } else {
            Synchronization::Exact
        },
        shape: if flags & 2 == 0 {
            Shape::Spread
        } else {
            Shape::Trapezoid
        },
        reject_illogical: flags & 0x18 == 0x18,
        forbid_overspeed: flags & 0x20 != 0,
        daring_fraction: if flags & 0xC0 == 0xC0 {
            b.f64()
        } else {
            d.daring_fraction
        },
    };
    let moderate = !absurd
        && !bounded
        && !options.reject_illogical
        && options.daring_fraction == d.daring_fraction
        && (1..=7).contains(&n)
        && (0..n).all(|j| {
            let s = [
                p.position[j],
                p.velocity[j],
                p.target_position[j],
                p.target_velocity[j],
                p.max_velocity[j],
                p.max_acceleration[j],
            ];
            // subnormal and tiny numbers included: their squares underflow, which step one
            // solves at scale (the test `a_tiny_start_speed_is_planned` in fuzz_short)
            s.iter().all(|x| x.is_finite() && x.abs() <= 1e3)
                && (1e-3..=1e3).contains(&p.max_velocity[j])
                && (1e-3..=1e3).contains(&p.max_acceleration[j])
                && p.velocity[j] <= p.max_velocity[j]
                && p.velocity[j] >= vmin[j]
                && p.target_velocity[j] <= p.max_velocity[j]
                && p.target_velocity[j] >= vmin[j]
                && (1e-3..=1e3).contains(&-vmin[j])
                && (1e-3..=1e3).contains(&-amin[j])
        });
    (p, options, moderate)
}

/// Checks a plan of `p` independently of what it stores: see the module doc.
pub fn check_plan(p: &AnyDofProblem, tr: &AnyDofTrajectory) -> Result<(), String> {
    let n = p.dof;
    let d = tr.duration();
    if !(d.is_finite() && (0.0..=MAX_DURATION).contains(&d)) {
        return Err(format!("duration {d}"));
    }
    if tr.dof() != n {
        return Err(format!("{} joints planned, {n} asked", tr.dof()));
    }
    for k in 0..=8 {
        let t = d * (k as f64 / 8.0);
        for (j, s) in tr.at(t)[..n].iter().enumerate() {
            if !(s.position.is_finite() && s.velocity.is_finite() && s.acceleration.is_finite()) {
                return Err(format!("joint {j}: sample at {t} s not finite: {s:?}"));
            }
        }
    }
    for j in 0..n {
        let prof = tr.profile(j).ok_or("no profile")?;
        let segs = prof.segments();
        let (p0, v0, pf, vm, am) = (
            p.position[j],
            p.velocity[j],
            p.target_position[j],
            p.max_velocity[j],
            p.max_acceleration[j],
        );
        let vmin = p.min_velocity.map_or(-vm, |m| m[j]);
        let amin = p.min_acceleration.map_or(-am, |m| m[j]);
        let fv = tr.final_velocity(j);
        if !tr.relaxed()[j] && fv != p.target_velocity[j] {
            return Err(format!("joint {j}: final velocity {fv} is not the target's {} and the joint is not relaxed", p.target_velocity[j]));
        }
        if !(fv <= vm && fv >= vmin) {
            return Err(format!(
                "joint {j}: final velocity {fv} outside the limits [{vmin}, {vm}]"
            ));
        }
        if tr.final_position(j) != pf {
            return Err(format!(
                "joint {j}: reports ending at {} not {pf}",
                tr.final_position(j)
            ));
        }
        // integrate the accelerations alone from the start state
        let (mut pos, mut vel) = (p0, v0);
        let (mut lo, mut hi) = (p0, p0);
        let (mut vlo, mut vhi) = (v0, v0);
        for (k, s) in segs.iter().enumerate() {
            if !(s.acceleration <= am * (1.0 + 1e-9) && s.acceleration >= amin * (1.0 + 1e-9)) {
                return Err(format!(
                    "joint {j}: segment {k} accelerates at {} outside [{amin}, {am}]",
                    s.acceleration
                ));
            }
            let end = segs.get(k + 1).map_or(d, |n| n.start_time).min(d);
            let dt = (end - s.start_time).max(0.0);
            // the extreme inside the segment, where the velocity passes zero
            if s.acceleration != 0.0 {
                let tz = -vel / s.acceleration;
                if tz > 0.0 && tz < dt {
                    let pz = pos + tz * (vel + 0.5 * s.acceleration * tz);
                    lo = lo.min(pz);
                    hi = hi.max(pz);
                }
            }
            pos += dt * (vel + 0.5 * s.acceleration * dt);
            vel += s.acceleration * dt;
            lo = lo.min(pos);
            hi = hi.max(pos);
            vlo = vlo.min(vel);
            vhi = vhi.max(vel);
        }
        let vm_both = vm.max(-vmin);
        let scale = 1.0 + p0.abs().max(pf.abs()) + vm_both * d + v0.abs() * d;
        let ptol = 1e-6 * scale;
        if !((pos - pf).abs() <= ptol) {
            return Err(format!(
                "joint {j}: the segments end at {pos}, not at the target {pf}"
            ));
        }
        // plus what f64 time near the end costs at the acceleration limit
        let vtol = 1e-6 * (1.0 + vm_both + v0.abs()) + 8.0 * f64::EPSILON * d * am.max(-amin);
        if !((vel - fv).abs() <= vtol) {
            return Err(format!(
                "joint {j}: the segments end at {vel} rad/s, not {fv}"
            ));
        }
        let within = vhi <= v0.max(vm) + vtol && vlo >= v0.min(vmin) - vtol;
        if !tr.overspeed_joints()[j] && !within {
            return Err(format!("joint {j}: reaches [{vlo}, {vhi}] rad/s beyond the limits [{vmin}, {vm}] without saying it overspeeds"));
        }
        // within the range, or no further out than it starts
        let (min, max) = (p.min_position[j].min(p0), p.max_position[j].max(p0));
        if !(lo >= min - ptol && hi <= max + ptol) {
            return Err(format!(
                "joint {j}: the path spans [{lo}, {hi}], outside [{min}, {max}]"
            ));
        }
    }
    Ok(())
}

/// One planner input (see the module doc).
pub fn plan_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    let (p, options, moderate) = plan_input(&mut b);
    let mut h = Fnv::default();
    match plan_any_dof(&p, &options) {
        Ok(tr) => {
            count(true);
            check_plan(&p, &tr).unwrap_or_else(|e| panic!("{e}\n{p:?}\n{options:?}"));
            hash_f64(&mut h, tr.duration());
            if p.dof == 3 {
                let q = Problem::<3> {
                    position: p.position[..3].try_into().unwrap(),
                    velocity: p.velocity[..3].try_into().unwrap(),
                    target_position: p.target_position[..3].try_into().unwrap(),
                    target_velocity: p.target_velocity[..3].try_into().unwrap(),
                    max_velocity: p.max_velocity[..3].try_into().unwrap(),
                    max_acceleration: p.max_acceleration[..3].try_into().unwrap(),
                    min_position: p.min_position[..3].try_into().unwrap(),
                    max_position: p.max_position[..3].try_into().unwrap(),
                    min_velocity: p.min_velocity.map(|m| m[..3].try_into().unwrap()),
                    min_acceleration: p.min_acceleration.map(|m| m[..3].try_into().unwrap()),
                };
                let c = plan(&q, &options).unwrap_or_else(|e| {
                    panic!("const-generic planner refuses what plan_any_dof planned: {e}")
                });
                assert_eq!(
                    c.duration().to_bits(),
                    tr.duration().to_bits(),
                    "const-generic and run-time planners differ"
                );
                for j in 0..3 {
                    assert_eq!(
                        c.profile(j),
                        tr.profile(j).unwrap(),
                        "joint {j}: the two planners differ"
                    );
                }
            }
        }
        Err(e) => refusal(&mut h, &e, p.dof, moderate.then_some(&MODERATE), || {
            format!("{p:?}\n{options:?}")
        }),
    }
    h.finish()
}

type Findings = std::cell::RefCell<(u64, Option<String>)>;

/// A refused call: counted; where the call was moderate (legal), a finding, counted in `store`
/// with the first kept (the error and `call`, the problem); the error must name a joint that
/// exists and say something; its kind hashed.
fn refusal(
    h: &mut Fnv,
    e: &PlanError,
    dof: usize,
    store: Option<&'static std::thread::LocalKey<Findings>>,
    call: impl FnOnce() -> String,
) {
    count(false);
    if let Some(store) = store {
        store.with(|m| {
            let mut m = m.borrow_mut();
            m.0 += 1;
            if m.1.is_none() {
                m.1 = Some(format!("{e}\n{}", call()));
            }
        });
    }
    if let Some(j) = e.joint() {
        assert!(j <= dof, "the error names joint {j} of {dof}");
    }
    assert!(!e.to_string().is_empty());
    h.write_u8(e.kind() as u8);
}

// ---------------------------------------------------------------------------------------------
// The third-order planner

thread_local! {
    static MODERATE_JERK: std::cell::RefCell<(u64, Option<String>)> = const { std::cell::RefCell::new((0, None)) };
    static MODERATE_JERK_SEEN: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Moderate third-order problems (finite, limits in [1e-2, 1e2], the target state reachable,
/// unbounded, the illogical allowed) refused on this thread, and the first of them.
pub fn moderate_jerk_refusals() -> (u64, Option<String>) {
    MODERATE_JERK.with(|m| m.borrow().clone())
}

/// Moderate third-order problems planned on this thread (refused or not): the claim above is
/// only worth as much as this count.
pub fn moderate_jerk_seen() -> u64 {
    MODERATE_JERK_SEEN.with(|m| m.get())
}

/// The problem and options of one third-order input, and whether it is moderate.
pub fn plan_jerk_input(b: &mut Bytes) -> (AnyDofJerkProblem, JerkOptions, bool) {
    let Header {
        flags,
        n,
        absurd,
        bounded,
        per_direction,
    } = header(b);
    let mut p = AnyDofJerkProblem::new(n.min(MAX_DOF));
    p.dof = n;
    let (mut vmin, mut amin) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    let mut moderate = !absurd && !bounded && flags & 0x18 != 0x18 && (1..=7).contains(&n);
    for j in 0..n.min(MAX_DOF) {
        if absurd {
            for x in [
                &mut p.position[j],
                &mut p.velocity[j],
                &mut p.acceleration[j],
                &mut p.target_position[j],
                &mut p.target_velocity[j],
                &mut p.target_acceleration[j],
                &mut p.max_velocity[j],
                &mut p.max_acceleration[j],
                &mut p.max_jerk[j],
            ] {
                *x = b.f64();
            }
            if bounded {
                p.min_position[j] = b.f64();
                p.max_position[j] = b.f64();
            }
            vmin[j] = -p.max_velocity[j];
            amin[j] = -p.max_acceleration[j];
            if per_direction {
                vmin[j] = b.f64();
                amin[j] = b.f64();
            }
            continue;
        }
        let (vm, am, jm) = (
            b.positive_in(1e-2, 1e2),
            b.positive_in(1e-2, 1e2),
            b.positive_in(1e-2, 1e2),
        );
        p.max_velocity[j] = vm;
        p.max_acceleration[j] = am;
        p.max_jerk[j] = jm;
        (vmin[j], amin[j]) = if per_direction {
            (-b.positive_in(1e-2, 1e2), -b.positive_in(1e-2, 1e2))
        } else {
            (-vm, -am)
        };
        p.position[j] = b.f64_in(-3.0, 3.0);
        p.target_position[j] = b.f64_in(-3.0, 3.0);
        // starts mostly within the limits, sometimes beyond them (braked first)
        p.velocity[j] = b.f64_in(1.2 * vmin[j], 1.2 * vm);
        p.acceleration[j] = if b.bool() {
            0.0
        } else {
            b.f64_in(1.2 * amin[j], 1.2 * am)
        };
        // a target state the joint can be in: its acceleration within the limits and the
        // velocity before it (where the acceleration was zero) too
        p.target_acceleration[j] = if b.bool() { 0.0 } else { b.f64_in(amin[j], am) };
        let af = p.target_acceleration[j];
        let shift = af * af.abs() / (2.0 * jm);
        let (lo, hi) = (vmin[j] + shift.max(0.0), vm + shift.min(0.0));
        p.target_velocity[j] = if lo > hi || b.bool() {
            0.0
        } else {
            b.f64_in(lo, hi)
        };
        if bounded {
            p.min_position[j] = b.f64_in(-4.0, -3.0);
            p.max_position[j] = b.f64_in(3.0, 4.0);
        }
        match b.u8() % 16 {
            1 => p.target_position[j] = p.position[j],
            2 if lo <= hi => p.target_velocity[j] = hi,
            3 => p.velocity[j] = vmin[j],
            4 => (p.velocity[j], p.acceleration[j]) = (0.0, 0.0),
            5 => p.acceleration[j] = am,
            6 if bounded => p.target_position[j] = p.max_position[j],
            7 if bounded => p.position[j] = p.min_position[j],
            _ => {}
        }
        // a target the joint cannot hold (lo > hi, the zero velocity fallback) is not moderate
        let before = p.target_velocity[j] - shift;
        moderate &= before <= vm && before >= vmin[j];
    }
    if per_direction {
        p.min_velocity = Some(vmin);
        p.min_acceleration = Some(amin);
    }
    // phase synchronisation asked (flag bit 1, the second-order shape's): half the time with
    // every start and target state moved onto the line through joint space, where it applies
    let phase = flags & 2 != 0;
    if phase && !absurd && b.bool() {
        let m = n.min(MAX_DOF);
        let delta: Vec<f64> = (0..m)
            .map(|j| p.target_position[j] - p.position[j])
            .collect();
        let r = (0..m)
            .max_by(|&x, &y| delta[x].abs().total_cmp(&delta[y].abs()))
            .unwrap_or(0);
        if m > 0 && delta[r] != 0.0 {
            let (sv0, sa0, svf, saf) = (
                p.velocity[r] / delta[r],
                p.acceleration[r] / delta[r],
                p.target_velocity[r] / delta[r],
                p.target_acceleration[r] / delta[r],
            );
            for j in 0..m {
                p.velocity[j] = sv0 * delta[j];
                p.acceleration[j] = sa0 * delta[j];
                p.target_velocity[j] = svf * delta[j];
                p.target_acceleration[j] = saf * delta[j];
            }
        }
    }
    // the draws above escape their ranges now and then (1 in 16): such a problem is not moderate
    moderate &= (0..n.min(MAX_DOF)).all(|j| {
        let lims = [
            p.max_velocity[j],
            p.max_acceleration[j],
            p.max_jerk[j],
            -vmin[j],
            -amin[j],
        ];
        let state = [
            p.position[j],
            p.target_position[j],
            p.velocity[j] / p.max_velocity[j],
            p.velocity[j] / vmin[j],
            p.acceleration[j] / p.max_acceleration[j],
            p.acceleration[j] / amin[j],
        ];
        // and the target one the joint can hold: its acceleration within the limits, the
        // velocity before it (where the acceleration was zero) too
        let af = p.target_acceleration[j];
        let before = p.target_velocity[j] - af * af.abs() / (2.0 * p.max_jerk[j]);
        // (on a limit itself, the acceleration not pointing back inside: it would have come
        // from beyond the limit)
        let on_limit = (p.target_velocity[j] == p.max_velocity[j] && af < 0.0)
            || (p.target_velocity[j] == vmin[j] && af > 0.0);
        let target = af <= p.max_acceleration[j]
            && af >= amin[j]
            && before <= p.max_velocity[j]
            && before >= vmin[j]
            && p.target_velocity[j] <= p.max_velocity[j]
            && p.target_velocity[j] >= vmin[j]
            && !on_limit;
        // and a start whose acceleration the jerk limit brings to zero within a few times the
        // velocity range (not a brake of thousands of rad/s over a million rad)
        let a0 = p.acceleration[j];
        let brake = a0 * a0 / (2.0 * p.max_jerk[j]) <= 10.0 * (p.max_velocity[j] - vmin[j]);
        // and time scales (velocity over acceleration, acceleration over jerk) of an arm's
        // joint, 10 ms to 100 s: a joint 10^4 s from its limit velocity stretches the others
        // to thousands of times their own time, where their ends are solved only to about
        // 1e-9 of the plan's duration at their velocity ranges (refused as a precision loss)
        let scales = [
            p.max_velocity[j] / p.max_acceleration[j],
            p.max_acceleration[j] / p.max_jerk[j],
            vmin[j] / amin[j],
            amin[j] / -p.max_jerk[j],
        ];
        let timed = scales.iter().all(|s| (1e-2..=1e2).contains(s));
        lims.iter().all(|l| (1e-2..=1e2).contains(l))
            && state.iter().all(|x| x.abs() <= 3.0)
            && target
            && brake
            && timed
    });
    let options = JerkOptions {
        synchronization: if flags & 1 == 0 {
            Synchronization::Paper
        } else {
            Synchronization::Exact
        },
        reject_illogical: flags & 0x18 == 0x18,
        phase,
    };
    (p, options, moderate)
}

/// The waypoints of one waypoint input: 0–4 of them, positions plausible (within ±3 rad, or on
/// or past the problem's bounds now and then) or absurd, a fixed velocity on some (within the
/// limits, or not).
fn waypoints_from(b: &mut Bytes, n: usize, absurd: bool, vmax: &[f64; MAX_DOF]) -> Vec<Waypoint> {
    let k = b.below(5);
    (0..k)
        .map(|_| {
            let pos: Vec<f64> = (0..n)
                .map(|_| if absurd { b.f64() } else { b.f64_in(-3.5, 3.5) })
                .collect();
            let mut w = Waypoint::new(&pos);
            if b.u8() % 4 == 0 {
                let mut v = [0.0; MAX_DOF];
                for (j, x) in v[..n].iter_mut().enumerate() {
                    *x = if absurd {
                        b.f64()
                    } else {
                        b.f64_in(-1.2 * vmax[j], 1.2 * vmax[j])
                    };
                }
                w.velocity = Some(v);
            }
            w
        })
        .collect()
}

/// One waypoint input (see the module doc).
pub fn waypoints_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    let third = b.bool();
    let sweeps = usize::from(b.u8() % 8 == 0);
    let options = WaypointOptions {
        sweeps,
        ..Default::default()
    };
    let mut h = Fnv::default();
    if third {
        let (mut p, _, _) = plan_jerk_input(&mut b);
        p.dof = p.dof.min(3);
        let absurd = !p.max_velocity[..p.dof]
            .iter()
            .all(|v| (1e-3..=1e3).contains(v));
        let wps = waypoints_from(&mut b, p.dof, absurd, &p.max_velocity);
        let mut out = Box::<JerkWaypointTrajectory>::default();
        match plan_waypoints_jerk(
            &JerkWaypointProblem {
                problem: p,
                waypoints: &wps,
            },
            &options,
            &mut out,
        ) {
            Ok(()) => {
                count(true);
                let n = p.dof;
                let k = wps.len();
                assert_eq!(out.waypoint_count(), k);
                for (s, sec) in out.sections().iter().enumerate() {
                    let mut q = p;
                    if s > 0 {
                        q.position = wps[s - 1].position;
                        q.velocity[..n].copy_from_slice(out.waypoint_velocity(s - 1).unwrap());
                        q.acceleration[..n]
                            .copy_from_slice(out.waypoint_acceleration(s - 1).unwrap());
                    }
                    if s < k {
                        q.target_position = wps[s].position;
                        q.target_velocity[..n].copy_from_slice(out.waypoint_velocity(s).unwrap());
                        q.target_acceleration[..n]
                            .copy_from_slice(out.waypoint_acceleration(s).unwrap());
                    }
                    for j in 0..n {
                        let c = joint_case!(q, j);
                        check_joint(
                            j,
                            &c,
                            sec.profile(j).expect("a profile per joint"),
                            false,
                            sec.duration(),
                        )
                        .unwrap_or_else(|e| panic!("section {s}: {e}\n{p:?}\n{wps:?}"));
                    }
                    hash_f64(&mut h, sec.duration());
                }
                for (w, wp) in wps.iter().enumerate() {
                    if let Some(v) = wp.velocity {
                        assert_eq!(
                            out.waypoint_velocity(w).unwrap(),
                            &v[..n],
                            "waypoint {w}: the fixed velocity not kept"
                        );
                    }
                }
            }
            Err(e) => refusal(&mut h, &e, p.dof, None, || String::new()),
        }
    } else {
        let (mut p, _, _) = plan_input(&mut b);
        p.dof = p.dof.min(3);
        let absurd = !p.max_velocity[..p.dof]
            .iter()
            .all(|v| (1e-3..=1e3).contains(v));
        let wps = waypoints_from(&mut b, p.dof, absurd, &p.max_velocity);
        let mut out = Box::<WaypointTrajectory>::default();
        match plan_waypoints(
            &WaypointProblem {
                problem: p,
                waypoints: &wps,
            },
            &options,
            &mut out,
        ) {
            Ok(()) => {
                count(true);
                let n = p.dof;
                let k = wps.len();
                assert_eq!(out.waypoint_count(), k);
                for (s, sec) in out.sections().iter().enumerate() {
                    let mut q = p;
                    if s > 0 {
                        q.position = wps[s - 1].position;
                        q.velocity[..n].copy_from_slice(out.waypoint_velocity(s - 1).unwrap());
                    }
                    if s < k {
                        q.target_position = wps[s].position;
                        q.target_velocity[..n].copy_from_slice(out.waypoint_velocity(s).unwrap());
                    }
                    check_plan(&q, sec)
                        .unwrap_or_else(|e| panic!("section {s}: {e}\n{p:?}\n{wps:?}"));
                    hash_f64(&mut h, sec.duration());
                }
                for (w, wp) in wps.iter().enumerate() {
                    if let Some(v) = wp.velocity {
                        assert_eq!(
                            out.waypoint_velocity(w).unwrap(),
                            &v[..n],
                            "waypoint {w}: the fixed velocity not kept"
                        );
                    }
                }
            }
            Err(e) => refusal(&mut h, &e, p.dof, None, || String::new()),
        }
    }
    h.finish()
}

/// One third-order planner input (see the module doc).
pub fn plan_jerk_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    let (p, options, moderate) = plan_jerk_input(&mut b);
    if moderate {
        MODERATE_JERK_SEEN.with(|m| m.set(m.get() + 1));
    }
    let mut h = Fnv::default();
    match plan_jerk_any_dof(&p, &options) {
        Ok(tr) => {
            count(true);
            assert_eq!(tr.dof(), p.dof);
            for j in 0..p.dof {
                let c = joint_case!(p, j);
                let prof = tr.profile(j).expect("a profile per joint");
                check_joint(j, &c, prof, tr.relaxed()[j], tr.duration())
                    .unwrap_or_else(|e| panic!("{e}\n{p:?}\n{options:?}"));
                for k in 0..=8 {
                    let s = prof.at(tr.duration() * (k as f64 / 8.0));
                    assert!(
                        s.position.is_finite()
                            && s.velocity.is_finite()
                            && s.acceleration.is_finite()
                            && s.jerk.is_finite(),
                        "joint {j}: sample {s:?}"
                    );
                }
            }
            hash_f64(&mut h, tr.duration());
            if tr.phase_synchronized() {
                // every joint on the line: the same fraction of its displacement done at every
                // sample, within the rounding of its own terms
                for k in 1..8 {
                    let t = tr.duration() * (k as f64 / 8.0);
                    let r = (0..p.dof)
                        .max_by(|&x, &y| {
                            (p.target_position[x] - p.position[x])
                                .abs()
                                .total_cmp(&(p.target_position[y] - p.position[y]).abs())
                        })
                        .unwrap_or(0);
                    let dr = p.target_position[r] - p.position[r];
                    let pr = tr.profile(r).unwrap().at(t).position;
                    let s = (pr - p.position[r]) / dr;
                    for j in 0..p.dof {
                        let d = p.target_position[j] - p.position[j];
                        let pj = tr.profile(j).unwrap().at(t).position;
                        let off = pj - (p.position[j] + d * s);
                        // rounding of the positions sampled (a path far from both ends sums
                        // terms far larger than either)
                        let scale = 1.0
                            + p.position[j].abs()
                            + p.target_position[j].abs()
                            + pj.abs()
                            + (pr.abs() + p.position[r].abs()) * (d / dr).abs();
                        // and the margin every plan's end is held to: its pieces' times solved to
                        // 1e-8 of the duration, at the joints' velocity ranges
                        let range = |k: usize| {
                            p.max_velocity[k] - p.min_velocity.map_or(-p.max_velocity[k], |m| m[k])
                        };
                        let margin = 1e-8 * tr.duration() * (range(j) + range(r) * (d / dr).abs());
                        assert!(
                            off.abs() <= 1e-9 * scale + margin,
                            "joint {j} off the line by {off} at {t}\n{p:?}"
                        );
                    }
                }
            }
            if p.dof == 3 {
                let a3 = |x: &[f64; MAX_DOF]| -> [f64; 3] { x[..3].try_into().unwrap() };
                let q = JerkProblem::<3> {
                    position: a3(&p.position),
                    velocity: a3(&p.velocity),
                    acceleration: a3(&p.acceleration),
                    target_position: a3(&p.target_position),
                    target_velocity: a3(&p.target_velocity),
                    target_acceleration: a3(&p.target_acceleration),
                    max_velocity: a3(&p.max_velocity),
                    max_acceleration: a3(&p.max_acceleration),
                    max_jerk: a3(&p.max_jerk),
                    min_velocity: p.min_velocity.as_ref().map(a3),
                    min_acceleration: p.min_acceleration.as_ref().map(a3),
                    min_position: a3(&p.min_position),
                    max_position: a3(&p.max_position),
                };
                let c = plan_jerk(&q, &options).unwrap_or_else(|e| {
                    panic!("const-generic planner refuses what plan_jerk_any_dof planned: {e}")
                });
                assert_eq!(
                    c.duration().to_bits(),
                    tr.duration().to_bits(),
                    "const-generic and run-time planners differ"
                );
                for j in 0..3 {
                    assert_eq!(
                        c.profile(j),
                        tr.profile(j).unwrap(),
                        "joint {j}: the two planners differ"
                    );
                }
            }
        }
        Err(e) => refusal(
            &mut h,
            &e,
            p.dof,
            moderate.then_some(&MODERATE_JERK),
            || format!("{p:?}\n{options:?}"),
        ),
    }
    h.finish()
}

// ---------------------------------------------------------------------------------------------
// The controller

thread_local! {
    /// Controllers built once per thread: (arm, replan latency) → a fresh controller to clone.
    static TEMPLATES: Vec<Controller> = {
        let mut v = Vec::new();
        for arm in [ArmModel::vicarm(), ArmModel::puma560(), ArmModel::stanford()] {
            for latency in [0.0, 0.02] {
                let mut c = ControllerConfig::paper();
                c.supervisor.replan_latency = latency;
                if arm.joints().iter().any(|j| !j.drive.no_load_speed.is_finite()) {
                    // an arm without drive data (the Stanford arm): limits given
                    c.max_velocity = Some(vec![1.0; arm.dof()]);
                    c.max_torque = Some(vec![60.0; arm.dof()]);
                }
                v.push(Controller::new(arm.clone(), c).expect("a default controller"));
            }
        }
        v
    };
}

/// A controller configured from the bytes: a default one of an arm (3 in 4), or one from
/// settings that may be out of range, which `Controller::new` must take or refuse typed.
fn controller_from(b: &mut Bytes) -> Option<Controller> {
    let pick = b.u8();
    let k = (pick as usize >> 2) % 6;
    if pick & 3 != 3 {
        return Some(TEMPLATES.with(|t| t[k].clone()));
    }
    let arm = [
        ArmModel::vicarm(),
        ArmModel::puma560(),
        ArmModel::stanford(),
    ][k / 2]
        .clone();
    let n = arm.dof();
    let mut c = ControllerConfig::paper();
    let vec_of = |b: &mut Bytes, lo: f64, hi: f64| {
        let len = if b.u8() % 16 == 15 {
            b.below(MAX_DOF + 2)
        } else {
            n
        };
        (0..len)
            .map(|_| b.positive_in(lo, hi))
            .collect::<Vec<f64>>()
    };
    let f = b.u8();
    if f & 1 != 0 {
        c.max_velocity = Some(vec_of(b, 0.01, 10.0));
    }
    if f & 2 != 0 {
        c.max_acceleration = Some(vec_of(b, 0.01, 100.0));
    }
    if f & 4 != 0 {
        c.max_torque = Some(vec_of(b, 0.1, 500.0));
    }
    if f & 8 != 0 {
        c.alarm_error = Some(vec_of(b, 1e-4, 1.0));
    }
    if f & 16 != 0 {
        c.dt = b.positive_in(1e-4, 1e-2);
        c.stale_after = b.positive_in(1e-4, 0.1);
        c.acceleration_margin = b.f64_in(0.0, 1.0);
        c.saturation_ticks = b.below(300);
        // limits per move and direction on half of these (no byte of its own, so that the
        // inputs found before read as they did)
        if c.saturation_ticks % 2 == 1 {
            c.acceleration_defaults = armctl::control::AccelerationDefaults::PerMove;
        }
    }
    if f & 32 != 0 {
        c.supervisor.ease = b.f64_in(0.0, 1.0);
        c.supervisor.min_fraction = b.f64_in(0.0, 1.0);
        c.supervisor.replan_latency = b.f64_in(0.0, 0.05);
        c.supervisor.max_replans = b.below(12) as u32;
        c.supervisor.min_samples = b.below(300);
        c.supervisor.state_samples = b.below(300);
        c.supervisor.action = if b.bool() {
            AlarmAction::Replan
        } else {
            AlarmAction::AbortAndHold
        };
        c.supervisor.enabled = b.u8() % 8 != 7;
    }
    if f & 64 != 0 {
        c.servo.integral_deadband = b.f64_in(0.0, 1e-3);
        c.servo.bumpless_time_constant = b.positive_in(1e-3, 1.0);
        c.plan.daring_fraction = b.f64_in(0.0, 1.0);
        c.plan.synchronization = if b.bool() {
            Synchronization::Exact
        } else {
            Synchronization::Paper
        };
        c.plan.reject_illogical = b.bool();
    }
    if f & 128 != 0 {
        c.max_torque_rate = Some(vec_of(b, 10.0, 1e5));
        c.stall_ticks = b.below(300);
        c.arrival_position = b.positive_in(1e-6, 0.1);
        c.servo.coupled_rate_limit = b.positive_in(0.1, 5.0);
    }
    match Controller::new(arm, c) {
        Ok(ctl) => Some(ctl),
        Err(e) => {
            assert!(!e.to_string().is_empty());
            assert!(
                !matches!(
                    e,
                    ControlError::NotStarted
                        | ControlError::Faulted
                        | ControlError::QueueFull { .. }
                ),
                "Controller::new: {e:?}"
            );
            None
        }
    }
}

/// The synthetic arm a controller input drives: it moves as the reference asks, scaled by
/// `follow` (below 1: it falls behind, the supervisor alarms and replans).
struct Synthetic {
    n: usize,
    q: [f64; MAX_DOF],
    v: [f64; MAX_DOF],
    t: f64,
    follow: f64,
}

/// Checks of one tick's result; the hash is fed what the controller answered. Whether it was
/// taken.
fn check_update(
    ctl: &Controller,
    before: (ControlState, Vec<f64>, usize),
    r: &Result<armctl::signals::Torques, ControlError>,
    h: &mut Fnv,
) -> bool {
    let n = ctl.dof();
    match r {
        Ok(tau) => {
            assert_eq!(tau.dof(), n);
            for (j, &u) in tau.iter().enumerate() {
                assert!(
                    u.is_finite(),
                    "joint {j}: command {u} (state {:?})",
                    ctl.state()
                );
                assert!(
                    u.abs() <= ctl.max_torque()[j] * (1.0 + 1e-12),
                    "joint {j}: command {u} beyond the torque limit {}",
                    ctl.max_torque()[j]
                );
                let step = ctl.max_torque_rate(j) * ctl.dt();
                let last = before.1[j];
                assert!(
                    (u - last).abs() <= step * (1.0 + 1e-9) + 1e-12 * last.abs(),
                    "joint {j}: command {last} → {u}, a step beyond the rate limit's {step}"
                );
                hash_f64(h, u);
            }
            for (j, s) in ctl.reference().iter().enumerate() {
                assert!(
                    s.position.is_finite() && s.velocity.is_finite() && s.acceleration.is_finite(),
                    "joint {j}: reference {s:?} (state {:?})",
                    ctl.state()
                );
            }
        }
        Err(e) => {
            assert!(
                matches!(
                    e,
                    ControlError::Length { .. }
                        | ControlError::NonFiniteTime { .. }
                        | ControlError::TimeNotAdvancing { .. }
                ),
                "update: {e:?}"
            );
            assert_eq!(ctl.state(), before.0, "a refused update changed the state");
            assert_eq!(
                &ctl.last_command()[..],
                &before.1[..],
                "a refused update changed the command"
            );
            assert_eq!(ctl.queued(), before.2, "a refused update changed the queue");
            h.write_u8(0xEE);
        }
    }
    h.write_u8(ctl.state() as u8);
    r.is_ok()
}

fn snapshot(ctl: &Controller) -> (ControlState, Vec<f64>, usize) {
    (ctl.state(), ctl.last_command().to_vec(), ctl.queued())
}

/// An accepted move's plan, checked: finite, ending at the target asked, at the velocity asked
/// or a relaxed one within the limit.
fn check_accepted(
    ctl: &Controller,
    target: &[f64],
    velocity: Option<&[f64]>,
    tr: &armctl::control::MotionPlan,
) {
    let n = ctl.dof();
    assert_eq!(tr.dof(), n);
    let d = tr.duration();
    assert!(d.is_finite() && d >= 0.0, "duration {d}");
    for j in 0..n {
        assert_eq!(
            tr.final_position(j),
            target[j],
            "joint {j}: the plan ends elsewhere"
        );
        let vf = velocity.map_or(0.0, |v| v[j]);
        let fv = tr.final_velocity(j);
        assert!(
            fv == vf || (tr.relaxed()[j] && fv.abs() <= ctl.max_velocity()[j]),
            "joint {j}: final velocity {fv} for {vf}"
        );
        let (lo, hi) = (
            ctl.model().joints()[j].min_position,
            ctl.model().joints()[j].max_position,
        );
        assert!(
            target[j] >= lo && target[j] <= hi,
            "joint {j}: target {} outside [{lo}, {hi}] accepted",
            target[j]
        );
    }
    for k in 0..=4 {
        for s in &tr.at(d * k as f64 / 4.0)[..n] {
            assert!(s.position.is_finite() && s.velocity.is_finite());
        }
    }
}

/// Whether `FUZZ_TRACE` is set: the controller case prints each call.
fn trace() -> bool {
    thread_local! {
        static TRACE: bool = std::env::var_os("FUZZ_TRACE").is_some();
    }
    TRACE.with(|t| *t)
}

/// One controller input (see the module doc).
pub fn controller_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    let mut h = Fnv::default();
    let Some(mut ctl) = controller_from(&mut b) else {
        return 1;
    };
    let n = ctl.dof();
    let dt = ctl.dt();
    let joints: Vec<(f64, f64)> = ctl
        .model()
        .joints()
        .iter()
        .map(|j| (j.min_position, j.max_position))
        .collect();
    let mut arm = Synthetic {
        n,
        q: [0.0; MAX_DOF],
        v: [0.0; MAX_DOF],
        t: 0.0,
        follow: 1.0,
    };
    for j in 0..n {
        let (lo, hi) = joints[j];
        arm.q[j] = if b.bool() {
            0.0f64.clamp(lo, hi)
        } else {
            lo + (hi - lo) * b.unit()
        };
    }
    let mut events: Vec<Event> = Vec::new();
    let mut started = false;
    for _ in 0..256 {
        if b.is_empty() {
            break;
        }
        let op = b.u8() % 16;
        if trace() {
            eprintln!(
                "op {op}: state {:?}, t {}, q {:?}",
                ctl.state(),
                arm.t,
                &arm.q[..n]
            );
        }
        match op {
            // a run of good ticks, the arm following the reference (well or badly)
            0..=5 => {
                let ticks = 1 + b.u8() as usize % 64 + if op == 0 { 200 } else { 0 };
                arm.follow = 1.3 * b.unit();
                let noise = 0.2 * b.unit();
                for k in 0..ticks {
                    arm.t += dt;
                    let m = Measurement::new(arm.t, &arm.q[..n], &arm.v[..n]).unwrap();
                    let before = snapshot(&ctl);
                    let r = ctl.update(arm.t, &m);
                    started |= check_update(&ctl, before, &r, &mut h);
                    // the arm moves as the reference asks, scaled, with a wobble
                    for j in 0..n {
                        let want = ctl.reference()[j].velocity;
                        let wobble = noise * ((k * 7 + j * 13) as f64).sin();
                        arm.v[j] = arm.follow * want * (1.0 + wobble);
                        arm.q[j] += arm.v[j] * dt;
                    }
                }
            }
            // one reading with absurd entries: NaN, infinities, 1e300
            6 => {
                arm.t += dt;
                let mut q = arm.q;
                let mut v = arm.v;
                for _ in 0..1 + b.below(3) {
                    let j = b.below(n);
                    if b.bool() {
                        q[j] = b.f64();
                    } else {
                        v[j] = b.f64();
                    }
                }
                let m = Measurement::new(arm.t, &q[..n], &v[..n]).unwrap();
                if trace() {
                    eprintln!("  reading {m:?}");
                }
                let before = snapshot(&ctl);
                let r = ctl.update(arm.t, &m);
                started |= check_update(&ctl, before, &r, &mut h);
            }
            // a time that stops, goes back, jumps, is NaN; a reading stale, early or reordered
            7 => {
                let step = match b.u8() % 10 {
                    0 => 0.0,
                    1 => -dt,
                    2 => f64::NAN,
                    3 => f64::INFINITY,
                    4 => 0.05,
                    5 => 1e-12,
                    6 => b.f64(),
                    _ => dt,
                };
                let t = arm.t + step;
                let mt = match b.u8() % 6 {
                    0 => t - b.f64_in(0.0, 0.1),
                    1 => t + b.f64_in(0.0, 0.01),
                    2 => b.f64(),
                    _ => t,
                };
                let m = Measurement::new(mt, &arm.q[..n], &arm.v[..n]).unwrap();
                let before = snapshot(&ctl);
                let r = ctl.update(t, &m);
                started |= check_update(&ctl, before, &r, &mut h);
                if r.is_ok() {
                    arm.t = t;
                }
            }
            // a plausible move, in range, maybe arriving moving
            8..=10 => {
                let target: Vec<f64> = joints
                    .iter()
                    .map(|&(lo, hi)| lo + (hi - lo) * b.unit())
                    .collect();
                let vel: Option<Vec<f64>> = b
                    .bool()
                    .then(|| (0..n).map(|_| b.f64_in(-0.5, 0.5)).collect());
                let queued = ctl.queued();
                match ctl.move_to(&target, vel.as_deref()) {
                    Ok(acc) => {
                        count(true);
                        check_accepted(&ctl, &target, vel.as_deref(), &acc.trajectory);
                        assert_eq!(ctl.queued(), queued + 1);
                        hash_f64(&mut h, acc.trajectory.duration());
                    }
                    Err(e) => {
                        count(false);
                        assert_eq!(ctl.queued(), queued, "a refused move was queued: {e}");
                        // the arguments are checked first, then the state
                        let finite = vel.as_ref().is_none_or(|v| v.iter().all(|x| x.is_finite()));
                        if finite && ctl.state() == ControlState::Fault {
                            assert_eq!(e, ControlError::Faulted);
                        } else if finite && !started {
                            assert_eq!(e, ControlError::NotStarted);
                        }
                        h.write_u8(0xAA);
                    }
                }
            }
            // an absurd move: any numbers, any length
            11 => {
                let len = if b.u8() % 4 == 3 {
                    b.below(MAX_DOF + 2)
                } else {
                    n
                };
                let target: Vec<f64> = (0..len).map(|_| b.f64()).collect();
                let vel: Option<Vec<f64>> = b.bool().then(|| (0..len).map(|_| b.f64()).collect());
                let queued = ctl.queued();
                match ctl.move_to(&target, vel.as_deref()) {
                    Ok(acc) => {
                        check_accepted(&ctl, &target, vel.as_deref(), &acc.trajectory);
                        assert_eq!(ctl.queued(), queued + 1);
                    }
                    Err(e) => {
                        assert_eq!(ctl.queued(), queued, "a refused move was queued: {e}");
                        if len != n {
                            assert!(matches!(e, ControlError::Length { .. }), "{e:?}");
                        }
                    }
                }
            }
            // a pose: reachable (forward kinematics of a configuration in range) or absurd
            12 => {
                let pose = if b.bool() {
                    let q: Vec<f64> = joints
                        .iter()
                        .map(|&(lo, hi)| lo + (hi - lo) * b.unit())
                        .collect();
                    armctl::arm::flange_pose(ctl.model(), &q).unwrap()
                } else {
                    use armctl::nalgebra::{Isometry3, Translation3, UnitQuaternion};
                    let (x, y, z) = (b.f64(), b.f64(), b.f64());
                    let (r, p, yaw) = (
                        b.f64_in(-3.0, 3.0),
                        b.f64_in(-3.0, 3.0),
                        b.f64_in(-3.0, 3.0),
                    );
                    Isometry3::from_parts(
                        Translation3::new(x, y, z),
                        UnitQuaternion::from_euler_angles(r, p, yaw),
                    )
                };
                let queued = ctl.queued();
                match ctl.move_to_pose(&pose) {
                    Ok(acc) => {
                        let target: Vec<f64> =
                            (0..n).map(|j| acc.trajectory.final_position(j)).collect();
                        check_accepted(&ctl, &target, None, &acc.trajectory);
                    }
                    Err(e) => assert_eq!(ctl.queued(), queued, "a refused pose was queued: {e}"),
                }
            }
            13 => {
                ctl.clear_fault();
                assert_ne!(ctl.state(), ControlState::Fault);
            }
            14 => {
                ctl.take_events(&mut events);
            }
            // a reading of the wrong joint count
            _ => {
                let m = loop {
                    let k = 1 + b.below(MAX_DOF);
                    if k != n {
                        break Measurement::new(arm.t + dt, &vec![0.0; k], &vec![0.0; k]).unwrap();
                    }
                };
                let before = snapshot(&ctl);
                let r = ctl.update(arm.t + dt, &m);
                assert!(matches!(r, Err(ControlError::Length { .. })), "{r:?}");
                check_update(&ctl, before, &r, &mut h);
            }
        }
        // what a fault says of itself
        if ctl.state() == ControlState::Fault {
            let home: Vec<f64> = joints
                .iter()
                .map(|&(lo, hi)| 0.0f64.clamp(lo, hi))
                .collect();
            let r = ctl.move_to(&home, None);
            assert!(r == Err(ControlError::Faulted), "a move in fault: {r:?}");
        }
    }
    ctl.take_events(&mut events);
    for e in &events {
        assert!(
            e.time.is_finite(),
            "event {e:?} at a time that is not finite"
        );
        if let EventKind::Fault { reason } = &e.kind {
            assert!(!reason.to_string().is_empty());
            if let Some(j) = reason.joint() {
                assert!(j < n, "fault names joint {j} of {n}");
            }
        }
        h.write_u8(e.kind.name().len() as u8);
    }
    h.finish()
}

// ---------------------------------------------------------------------------------------------
// The plant and the URDF reader (the older targets)

/// Arbitrary torques (NaN and infinities included) into the full plant: each step refuses with
/// a typed error, leaving the state as it was, or leaves a finite state.
pub fn plant_case(bytes: &[u8]) -> u64 {
    thread_local! {
        static PLANT: Plant = {
            let mut p = Plant::new(ArmModel::puma560(), PlantConfig::default(), 3).unwrap();
            p.set_brakes(false);
            p
        };
    }
    let mut plant = PLANT.with(|p| p.clone());
    let mut h = Fnv::default();
    let mut b = Bytes::new(bytes);
    if b.u8() % 4 == 3 {
        plant
            .set_payload(Payload::from_components(
                b.positive_in(0.1, 20.0),
                [0.0, 0.0, 0.05],
                [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
            ))
            .ok();
    }
    for _ in 0..200 {
        if b.is_empty() {
            break;
        }
        let mut torque = [0.0; 6];
        for t in &mut torque {
            *t = b.f64_in(-100.0, 100.0);
        }
        let before = *plant.state();
        match plant.step(&torque) {
            Ok(()) => {
                let s = plant.state();
                assert!(
                    s.position[..6]
                        .iter()
                        .chain(&s.velocity[..6])
                        .all(|x| x.is_finite()),
                    "non-finite state"
                );
                hash_f64(&mut h, s.position[1]);
            }
            Err(e) => {
                assert_eq!(
                    &before.position[..6],
                    &plant.state().position[..6],
                    "an error changed the state: {e}"
                );
                h.write_u8(0xEE);
            }
        }
    }
    h.finish()
}

/// Arbitrary text as a URDF: a model or a typed error, never a panic; a model that loads is
/// valid and has a flange pose at zero.
pub fn urdf_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    // one input in eight: the bytes as text (what cargo-fuzz's mutations explore); the rest: a
    // published-style URDF mutated (most reach the chain builder, the inertia checks, the limits)
    let owned;
    let text = if b.u8().is_multiple_of(8) {
        let Ok(text) = std::str::from_utf8(b.rest()) else {
            return 0;
        };
        text
    } else {
        owned = mutate_text(
            &mut b,
            URDF,
            &URDF_VALUES,
            &URDF_KEYS,
            &['<', '>', '/', '"', '=', ' ', '\n', '-', '.', 'e', '\u{e9}'],
        );
        owned.as_str()
    };
    match ArmModel::from_urdf_str(text) {
        Ok(model) => {
            assert!(model.validate().is_ok());
            let n = model.dof();
            assert!((1..=MAX_DOF).contains(&n), "{n} joints");
            // at the middle of each range (0 where it is unbounded): a finite pose, a mass
            // matrix that factors, finite gravity torques
            let q: Vec<f64> = model
                .joints()
                .iter()
                .map(|j| {
                    if j.min_position.is_finite() && j.max_position.is_finite() {
                        0.5 * (j.min_position + j.max_position)
                    } else {
                        0.0
                    }
                })
                .collect();
            let pose =
                armctl::arm::flange_pose(&model, &q).expect("the flange of an accepted model");
            assert!(
                pose.translation.vector.iter().all(|x| x.is_finite()),
                "flange at {pose:?}"
            );
            let mut m = vec![0.0; n * n];
            if armctl::arm::dynamics::mass_matrix(&model, &q, &mut m).is_ok() {
                assert!(m.iter().all(|x| x.is_finite()), "mass matrix {m:?}");
            }
            // a controller of it: built, or a typed refusal
            match Controller::new(model, ControllerConfig::paper()) {
                Ok(c) => assert_eq!(c.dof(), n),
                Err(e) => assert!(!e.to_string().is_empty()),
            }
            count(true);
            n as u64
        }
        Err(e) => {
            count(false);
            let text = e.to_string();
            // urdf-rs 0.10 re-serialises the XML through RustyXML, whose attributes sit in a
            // randomly seeded HashMap: of two bad attributes in one element, either may be the
            // one a malformed URDF's message names (found by the first 10⁶ run). The refusal is
            // the same; only its class is hashed.
            if text.contains("malformed URDF") {
                1
            } else {
                text.len() as u64
            }
        }
    }
}

/// The URDF the structured URDF inputs start from: six joints, fixed frames, a tool with mass.
const URDF: &str = include_str!("../../armctl/tests/data/arm6.urdf");

const URDF_VALUES: [&str; 20] = [
    "nan",
    "inf",
    "-inf",
    "-0.0",
    "0",
    "1e308",
    "-1e308",
    "1e-320",
    "-1",
    "1e100",
    "3.5",
    "\"\"",
    "x",
    "0 0",
    "0 0 0 0",
    "1e6",
    "revolute",
    "prismatic",
    "fixed",
    "continuous",
];

const URDF_KEYS: [&str; 12] = [
    "<link name=\"",
    "<joint name=\"j\" type=\"",
    "<parent link=\"",
    "<child link=\"",
    "<axis xyz=\"",
    "<origin xyz=\"",
    "<mass value=\"",
    "<inertia ixx=\"",
    "<limit lower=\"",
    "<limit effort=\"",
    "<mimic joint=\"",
    "</robot>",
];
