//! Times one planner per call on the problems of a file written by
//! `bench/planner_vs_ruckig_cpp.py`, for its side-by-side table with Ruckig's C++ (whose driver,
//! `bench/ruckig_native/ruckig_timing.cpp`, reads and writes the same files). Usage:
//!
//! ```text
//! plan_timing <into|value|dyn|paper|rsruckig> PROBLEMS OUT [WARMUP]
//! ```
//!
//! * `into`: armctl's `plan_into` into a trajectory made beforehand (as Ruckig's `calculate`
//!   fills a `Trajectory` it is given); `value`: `plan`, the trajectory returned by value;
//!   `dyn`: `plan_any_dof`, the run-time joint count. All with `Synchronization::Exact` (Ruckig's
//!   `Time` synchronisation) and illogical calls planned, not refused, as Ruckig plans them.
//!   `paper`: `plan_into` with the paper's policy, whose durations differ from Ruckig's by design
//!   where a blocked interval lengthens Ruckig's (for checking that a comparison sees it).
//! * `rsruckig`: the Rust port of Ruckig, `calculate` into a `Trajectory` made beforehand.
//!
//! PROBLEMS: "ACPB", u32 version 1, u32 dofs, u32 count, u32 order (2 or 3), u32 flags (bit 0:
//! per-direction limits), then per problem 11 arrays of `dofs` f64: p0 v0 a0 pf vf af vmax vmin
//! amax amin jmax (little endian). OUT: "ACPR", u32 version 1, u32 count, u64 clock overhead (the
//! median of an empty timed interval, ns), then count f64 durations (s, NaN where the call
//! failed), count u64 times (ns), count i32 codes (0 planned; armctl: -1 refused; rsruckig:
//! its result, -1 for an error), and a u64: the time of `count` calls back to back, cycling
//! through the first 4096 problems, with the clock read only at its ends (ns).
//!
//! Each problem is built before the clock starts; the clock brackets the planning call alone.
//! WARMUP (default 1000) problems are planned untimed first, then the back-to-back calls, then
//! the problems one at a time. For a third-order file only `into` (armctl's `plan_jerk_into`,
//! `Synchronization::Exact`) and `rsruckig` run; the other entries exit with status 3. Per-direction limits (flag bit 0) go to armctl's
//! `min_velocity`/`min_acceleration`.

use armctl::plan::{
    plan, plan_any_dof, plan_into, plan_jerk_into, AnyDofProblem, JerkOptions, JerkProblem,
    JerkTrajectory, PlanOptions, Problem, Synchronization, Trajectory,
};
use std::hint::black_box;
use std::io::{Read, Write};
use std::process::exit;
use std::time::Instant;

/// Whether armctl's `Problem` takes per-direction limits (`min_velocity`, `min_acceleration`).
const ARMCTL_PER_DIRECTION: bool = true;

/// The back-to-back pass cycles through this many problems (built beforehand), as the
/// criterion benchmark `plan` does, so that its inputs stay in cache.
const BATCH: usize = 4096;

struct Problems {
    dofs: usize,
    count: usize,
    order: u32,
    per_direction: bool,
    data: Vec<f64>,
}

impl Problems {
    /// Problem `k`'s array `field` (0 p0 … 10 jmax).
    fn col<const N: usize>(&self, k: usize, field: usize) -> [f64; N] {
        let s = (k * 11 + field) * N;
        self.data[s..s + N].try_into().unwrap()
    }

    fn slice(&self, k: usize, field: usize) -> &[f64] {
        let s = (k * 11 + field) * self.dofs;
        &self.data[s..s + self.dofs]
    }
}

fn die(msg: &str, status: i32) -> ! {
    eprintln!("plan_timing: {msg}");
    exit(status)
}

fn read(path: &str) -> Problems {
    let mut b = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut b))
        .unwrap_or_else(|e| die(&format!("{path}: {e}"), 2));
    let u = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap());
    if b.len() < 24 || &b[..4] != b"ACPB" || u(4) != 1 {
        die("not a problems file (version 1)", 2);
    }
    let (dofs, count, order, flags) = (u(8) as usize, u(12) as usize, u(16), u(20));
    let data: Vec<f64> = b[24..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    if data.len() != count * 11 * dofs {
        die("short problems file", 2);
    }
    Problems {
        dofs,
        count,
        order,
        per_direction: flags & 1 != 0,
        data,
    }
}

fn problem<const N: usize>(ps: &Problems, k: usize) -> Problem<N> {
    Problem {
        velocity: ps.col(k, 1),
        target_velocity: ps.col(k, 4),
        min_velocity: ps.per_direction.then(|| ps.col(k, 7)),
        min_acceleration: ps.per_direction.then(|| ps.col(k, 9)),
        ..Problem::rest_to_rest(ps.col(k, 0), ps.col(k, 3), ps.col(k, 6), ps.col(k, 8))
    }
}

fn jerk_problem<const N: usize>(ps: &Problems, k: usize) -> JerkProblem<N> {
    JerkProblem {
        velocity: ps.col(k, 1),
        acceleration: ps.col(k, 2),
        target_velocity: ps.col(k, 4),
        target_acceleration: ps.col(k, 5),
        min_velocity: ps.per_direction.then(|| ps.col(k, 7)),
        min_acceleration: ps.per_direction.then(|| ps.col(k, 9)),
        ..JerkProblem::rest_to_rest(
            ps.col(k, 0),
            ps.col(k, 3),
            ps.col(k, 6),
            ps.col(k, 8),
            ps.col(k, 10),
        )
    }
}

/// Third order: `plan_jerk_into` with `Synchronization::Exact` (Ruckig's `Time`), illogical
/// calls planned.
fn armctl_jerk_n<const N: usize>(ps: &Problems, warmup: usize) -> Timings {
    let o = JerkOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        phase: false,
    };
    let mut out = JerkTrajectory::<N>::default();
    time_each(
        ps.count,
        warmup,
        |k| jerk_problem::<N>(ps, k),
        |p| match plan_jerk_into(p, &o, &mut out) {
            Ok(()) => Ok(out.duration()),
            Err(_) => Err(-1),
        },
    )
}

fn dyn_problem(ps: &Problems, k: usize) -> AnyDofProblem {
    let n = ps.dofs;
    let mut d = AnyDofProblem::new(n);
    for (dst, field) in [
        (&mut d.position, 0),
        (&mut d.velocity, 1),
        (&mut d.target_position, 3),
        (&mut d.target_velocity, 4),
        (&mut d.max_velocity, 6),
        (&mut d.max_acceleration, 8),
    ] {
        dst[..n].copy_from_slice(ps.slice(k, field));
    }
    // per-direction limits: fields 7 (vmin) and 9 (amin)
    if ps.per_direction {
        let (mut vmin, mut amin) = ([-1.0; armctl::MAX_DOF], [-1.0; armctl::MAX_DOF]);
        vmin[..n].copy_from_slice(ps.slice(k, 7));
        amin[..n].copy_from_slice(ps.slice(k, 9));
        d.min_velocity = Some(vmin);
        d.min_acceleration = Some(amin);
    }
    d
}

struct Timings {
    duration: Vec<f64>,
    ns: Vec<u64>,
    code: Vec<i32>,
    /// The time of `count` calls back to back (cycling through the first `BATCH` problems, built
    /// beforehand) with the clock read only at its ends (ns).
    batch_ns: u64,
}

fn clock_overhead() -> u64 {
    let mut t: Vec<u64> = (0..20001)
        .map(|_| {
            let a = Instant::now();
            let b = Instant::now();
            (b - a).as_nanos() as u64
        })
        .collect();
    let m = t.len() / 2;
    *t.select_nth_unstable(m).1
}

/// Times `call` on each problem in turn (after `warmup` untimed calls); `make` builds the
/// problem before the clock starts and `call` returns the duration (None: failed).
fn time_each<P, C: FnMut(&P) -> Result<f64, i32>>(
    count: usize,
    warmup: usize,
    make: impl Fn(usize) -> P,
    mut call: C,
) -> Timings {
    for k in 0..warmup.min(count) {
        let p = make(k);
        black_box(call(black_box(&p))).ok();
    }
    let all: Vec<P> = (0..count.min(BATCH)).map(&make).collect();
    let t0 = Instant::now();
    for p in all.iter().cycle().take(count) {
        black_box(call(black_box(p))).ok();
    }
    let batch_ns = t0.elapsed().as_nanos() as u64;
    drop(all);
    let mut t = Timings {
        duration: vec![f64::NAN; count],
        ns: vec![0; count],
        code: vec![0; count],
        batch_ns,
    };
    for k in 0..count {
        let p = make(k);
        let t0 = Instant::now();
        let r = call(black_box(&p));
        let t1 = Instant::now();
        t.ns[k] = (t1 - t0).as_nanos() as u64;
        match black_box(r) {
            Ok(d) => t.duration[k] = d,
            Err(c) => t.code[k] = c,
        }
    }
    t
}

fn options(synchronization: Synchronization) -> PlanOptions {
    PlanOptions {
        synchronization,
        reject_illogical: false,
        ..Default::default()
    }
}

fn armctl_n<const N: usize>(ps: &Problems, entry: &str, warmup: usize) -> Timings {
    let o = options(if entry == "paper" {
        Synchronization::Paper
    } else {
        Synchronization::Exact
    });
    match entry {
        "into" | "paper" => {
            let mut out = Trajectory::<N>::default();
            time_each(
                ps.count,
                warmup,
                |k| problem::<N>(ps, k),
                |p| match plan_into(p, &o, &mut out) {
                    Ok(()) => Ok(out.duration()),
                    Err(_) => Err(-1),
                },
            )
        }
        "value" => time_each(
            ps.count,
            warmup,
            |k| problem::<N>(ps, k),
            |p| plan(p, &o).map(|t| t.duration()).map_err(|_| -1),
        ),
        _ => unreachable!(),
    }
}

fn rsruckig_n<const N: usize>(ps: &Problems, warmup: usize) -> Timings {
    use rsruckig::prelude::{
        DataArrayOrVec, IgnoreErrorHandler, InputParameter, Ruckig, Trajectory as RTrajectory,
    };
    let mut otg = Ruckig::<N, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = RTrajectory::<N>::new(None);
    let make = |k: usize| {
        let mut inp = InputParameter::<N>::new(None);
        inp.current_position = DataArrayOrVec::Stack(ps.col(k, 0));
        inp.current_velocity = DataArrayOrVec::Stack(ps.col(k, 1));
        inp.current_acceleration = DataArrayOrVec::Stack(ps.col(k, 2));
        inp.target_position = DataArrayOrVec::Stack(ps.col(k, 3));
        inp.target_velocity = DataArrayOrVec::Stack(ps.col(k, 4));
        inp.target_acceleration = DataArrayOrVec::Stack(ps.col(k, 5));
        inp.max_velocity = DataArrayOrVec::Stack(ps.col(k, 6));
        inp.max_acceleration = DataArrayOrVec::Stack(ps.col(k, 8));
        inp.max_jerk = DataArrayOrVec::Stack(ps.col(k, 10));
        if ps.per_direction {
            inp.min_velocity = Some(DataArrayOrVec::Stack(ps.col(k, 7)));
            inp.min_acceleration = Some(DataArrayOrVec::Stack(ps.col(k, 9)));
        }
        inp
    };
    time_each(ps.count, warmup, make, |inp| {
        match otg.calculate(inp, &mut traj) {
            Ok(rsruckig::prelude::RuckigResult::Working) => Ok(traj.get_duration()),
            Ok(r) => Err(r as i32),
            Err(_) => Err(-1),
        }
    })
}

fn dispatch(ps: &Problems, entry: &str, warmup: usize) -> Timings {
    macro_rules! by_n {
        ($f:ident $(, $a:expr)*) => {
            match ps.dofs {
                1 => $f::<1>(ps $(, $a)*),
                2 => $f::<2>(ps $(, $a)*),
                3 => $f::<3>(ps $(, $a)*),
                4 => $f::<4>(ps $(, $a)*),
                5 => $f::<5>(ps $(, $a)*),
                6 => $f::<6>(ps $(, $a)*),
                7 => $f::<7>(ps $(, $a)*),
                _ => die("dofs must be 1 to 7", 2),
            }
        };
    }
    if entry == "rsruckig" {
        return by_n!(rsruckig_n, warmup);
    }
    if ps.order == 3 {
        if entry != "into" {
            die("third order: only the entry into", 3);
        }
        return by_n!(armctl_jerk_n, warmup);
    }
    if ps.per_direction && !ARMCTL_PER_DIRECTION {
        die("armctl takes no per-direction limits", 3);
    }
    match entry {
        "into" | "value" | "paper" => by_n!(armctl_n, entry, warmup),
        "dyn" => {
            let o = options(Synchronization::Exact);
            time_each(
                ps.count,
                warmup,
                |k| dyn_problem(ps, k),
                |p| plan_any_dof(p, &o).map(|t| t.duration()).map_err(|_| -1),
            )
        }
        _ => die("entry: into, value, dyn, paper or rsruckig", 2),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        die(
            "usage: plan_timing <into|value|dyn|rsruckig> PROBLEMS OUT [WARMUP]",
            2,
        );
    }
    let warmup = args.get(4).map_or(1000, |s| {
        s.parse().unwrap_or_else(|_| die("WARMUP: a count", 2))
    });
    let ps = read(&args[2]);
    let overhead = clock_overhead();
    let t = dispatch(&ps, &args[1], warmup);
    let mut b = Vec::with_capacity(20 + ps.count * 20);
    b.extend_from_slice(b"ACPR");
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&(ps.count as u32).to_le_bytes());
    b.extend_from_slice(&overhead.to_le_bytes());
    t.duration
        .iter()
        .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    t.ns.iter()
        .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    t.code
        .iter()
        .for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    b.extend_from_slice(&t.batch_ns.to_le_bytes());
    std::fs::File::create(&args[3])
        .and_then(|mut f| f.write_all(&b))
        .unwrap_or_else(|e| die(&format!("{}: {e}", args[3]), 2));
}
