//! The core's fuzz targets in the normal suite: a few seconds of each, seeded, with the same
//! decoding and checks as the cargo-fuzz targets (`fuzz/`) and the long driver (the example
//! `fuzz_count`; its counts are in BENCHMARKS.md). The long runs are `#[ignore]`d here:
//! `ARMCTL_FUZZ_INPUTS=1000000 cargo test --release -p armctl --test fuzz_short -- --ignored`.
//! Each input that once broke a promise is kept below as a regression.

use armctl_support::fuzz_cases;
use armctl_support::fuzz_input;

use armctl::plan::{plan_any_dof, AnyDofProblem, PlanOptions};
use fuzz_input::drive;

fn long_inputs() -> u64 {
    std::env::var("ARMCTL_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000)
}

/// Any panic of the planner, any plan that does not end where asked, exceeds a limit or leaves
/// its range, a moderate problem of this seed refused, the two planners disagreeing.
#[test]
fn planner_inputs() {
    drive("plan", 11, 200_000, 160, |b| {
        fuzz_cases::plan_case(b);
    });
    // none of this seed's moderate problems is refused (nor any of 4·10⁸ in the long runs since
    // issue 15's fixes: BENCHMARKS.md)
    let (moderate, first) = fuzz_cases::moderate_refusals();
    assert_eq!(moderate, 0, "{}", first.unwrap_or_default());
}

/// The same for the third-order planner: a panic, a plan that a joint-by-joint check of its
/// pieces finds off its target or beyond a limit or its range, a moderate problem refused, the
/// two planners (const-generic and run-time) disagreeing.
#[test]
fn third_order_planner_inputs() {
    drive("plan_jerk", 15, 50_000, 240, |b| {
        fuzz_cases::plan_jerk_case(b);
    });
    let (moderate, first) = fuzz_cases::moderate_jerk_refusals();
    assert_eq!(moderate, 0, "{}", first.unwrap_or_default());
    // a filter that let nothing through would make the claim empty
    let seen = fuzz_cases::moderate_jerk_seen();
    assert!(
        seen > 2_000,
        "only {seen} moderate problems in 50 000 inputs"
    );
}

/// The waypoint planners of both orders: a panic, a section that the single-plan checks find
/// off its waypoint or beyond a limit, a fixed pass-through velocity not kept.
#[test]
fn waypoint_inputs() {
    drive("waypoints", 16, 3_000, 400, |b| {
        fuzz_cases::waypoints_case(b);
    });
}

/// Any panic of the controller, a NaN or an over-limit command, an untyped refusal, a refused
/// call that changed the state, an accepted move that does not end at its target.
#[test]
fn controller_inputs() {
    drive("controller", 12, 3_000, 512, |b| {
        fuzz_cases::controller_case(b);
    });
}

/// Any panic of the plant, a non-finite state, an error that changed the state.
#[test]
fn plant_inputs() {
    drive("plant", 13, 2_000, 1200, |b| {
        fuzz_cases::plant_case(b);
    });
}

/// Any panic of the URDF reader, an accepted model whose flange is not finite, whose mass
/// matrix is not, or that a controller cannot be built on without a typed error (the first
/// seeded run found a joint origin of 1e308 m accepted: its flange was at ±inf).
#[test]
fn urdf_inputs() {
    drive("urdf", 14, 2_000, 1024, |b| {
        fuzz_cases::urdf_case(b);
    });
}

/// The same bytes, the same bits (catches a case that reads the clock, a thread-local left
/// changed, hash-map order).
#[test]
fn the_same_bytes_give_the_same_bits() {
    let mut rng = fuzz_input::SplitMix(5);
    let mut buf = Vec::new();
    for _ in 0..50 {
        rng.fill(&mut buf, 512);
        assert_eq!(
            fuzz_cases::controller_case(&buf),
            fuzz_cases::controller_case(&buf)
        );
        assert_eq!(fuzz_cases::plan_case(&buf), fuzz_cases::plan_case(&buf));
        assert_eq!(
            fuzz_cases::plan_jerk_case(&buf),
            fuzz_cases::plan_jerk_case(&buf)
        );
    }
}

/// The independent plan check can fail: a plan checked against a problem with another target
/// or a lower acceleration limit is refused (catches a check that passes anything).
#[test]
fn the_plan_check_rejects_a_wrong_plan() {
    let mut p = AnyDofProblem::new(2);
    p.target_position[..2].copy_from_slice(&[1.0, -0.5]);
    p.max_velocity[..2].copy_from_slice(&[1.0, 1.0]);
    p.max_acceleration[..2].copy_from_slice(&[2.0, 2.0]);
    let tr = plan_any_dof(&p, &PlanOptions::default()).unwrap();
    fuzz_cases::check_plan(&p, &tr).unwrap();
    let mut q = p;
    q.target_position[1] = -0.6;
    assert!(fuzz_cases::check_plan(&q, &tr).is_err());
    let mut q = p;
    q.max_acceleration[0] = 1.0;
    assert!(fuzz_cases::check_plan(&q, &tr).is_err());
    let mut q = p;
    q.max_position[0] = 0.9;
    assert!(fuzz_cases::check_plan(&q, &tr).is_err());
}

/// Found by the fuzzer: a joint with no displacement whose start speed is so small that its
/// square underflows — 5e-324 rad/s beside a joint that sets the duration (the exact
/// synchronisation), or -2.09e-160 rad/s on its own — is planned (resting, or a braking of no
/// length), as 1e-310 and +1e-160 rad/s are. Catches a step one that squares such a speed
/// unscaled (it refused them as "duration … cannot be taken" and as a precision loss).
#[test]
fn a_tiny_start_speed_is_planned() {
    let mut p = AnyDofProblem::new(2);
    p.target_position[0] = 1.0;
    p.max_velocity[..2].copy_from_slice(&[1.0, 0.65]);
    p.max_acceleration[..2].copy_from_slice(&[100.0, 8.0]);
    p.position[1] = -1.28;
    p.target_position[1] = -1.28;
    p.velocity[1] = 5e-324;
    let o = PlanOptions {
        synchronization: armctl::plan::Synchronization::Exact,
        ..Default::default()
    };
    let tr = plan_any_dof(&p, &o).expect("resting is a plan");
    fuzz_cases::check_plan(&p, &tr).unwrap();
    let mut q = AnyDofProblem::new(1);
    q.position[0] = -0.5872739757381549;
    q.target_position[0] = q.position[0];
    q.velocity[0] = -2.0885863718834453e-160;
    q.max_velocity[0] = 5.6;
    q.max_acceleration[0] = 3.7;
    let tr = plan_any_dof(&q, &PlanOptions::default()).expect("a brake of no length is a plan");
    fuzz_cases::check_plan(&q, &tr).unwrap();
}

/// Found by the 10⁸-input run (20 such): six joints, the paper's synchronisation with the
/// spread shape, one joint (5) with a 0.0117 rad/s limit, 455 rad/s² and a start speed of
/// 1.2e-11 rad/s, 0.305 rad to go in the slow joint's time. Its braking distance (1.5e-7 rad)
/// is far above rounding, so it is planned, and the plan integrated from its start lands.
/// Catches a spread shape that drops the tiny braking ramp under the time resolution of the
/// long plan (it was refused as a precision loss: "the plan would end at -1.2055…").
#[test]
fn a_slow_joint_is_planned() {
    let mut p = AnyDofProblem::new(6);
    p.position[..6].copy_from_slice(&[
        -2.0557106889448384,
        -1.5632410162508583,
        -1.0207827878233005,
        1.443488212405585,
        -1.5070267795834287,
        -1.510322728313115,
    ]);
    p.velocity[..6].copy_from_slice(&[
        -1.2986774007339126,
        -0.09587036610949035,
        -0.513841236006035,
        -0.0012829714239335024,
        0.0010180349348054489,
        1.1696892449576474e-11,
    ]);
    p.target_position[..6].copy_from_slice(&[
        2.832913710231174,
        -2.9364614328221563,
        -1.0207827878233005,
        -1.8335088120851453,
        -1.4962233920805676,
        -1.205539024948501,
    ]);
    p.target_velocity[..6].copy_from_slice(&[
        -0.745270321452422,
        0.0,
        0.0,
        0.0,
        0.0010951922166268606,
        0.0,
    ]);
    p.max_velocity[..6].copy_from_slice(&[
        1.4953093872695244,
        0.18563092959243188,
        0.6917483299573444,
        0.0012829714239335024,
        0.0010951922166268606,
        0.011696892449576474,
    ]);
    p.max_acceleration[..6].copy_from_slice(&[
        1.2059535677912199,
        2.629833677339654,
        0.00250932832191966,
        21.40852317586813,
        26.289098424184722,
        455.43602655069805,
    ]);
    let o = PlanOptions {
        reject_illogical: false,
        ..Default::default()
    };
    let tr = plan_any_dof(&p, &o).expect("a legal call");
    fuzz_cases::check_plan(&p, &tr).unwrap();
}

#[test]
#[ignore]
fn long_planner_run() {
    drive("plan", 101, long_inputs(), 160, |b| {
        fuzz_cases::plan_case(b);
    });
}

#[test]
#[ignore]
fn long_controller_run() {
    drive("controller", 102, long_inputs(), 512, |b| {
        fuzz_cases::controller_case(b);
    });
}
