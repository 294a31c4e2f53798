//! The command line's fuzz targets in the normal suite: a few seconds of each, seeded, with the
//! same generation and checks as the cargo-fuzz targets (`fuzz/`) and the long driver (the
//! example `fuzz_cli_count`; counts in BENCHMARKS.md). The inputs that once broke a promise are
//! kept as regressions.

use armctl_support::fuzz_cli_cases;

use armctl_cli::scenario::{ErrorKind, Scenario};
use armctl_support::fuzz_input::drive;
use fuzz_cli_cases::SCENARIO;
use std::path::Path;

/// A scenario reader that panics, accepts what its run cannot do (a plant that fails, a move
/// the controller then refuses, a NaN command), or refuses without a file and line.
#[test]
fn scenario_inputs() {
    drive("scenario", 21, 3_000, 64, |b| {
        fuzz_cli_cases::scenario_case(b);
    });
}

/// `armctl plan` panicking, printing a plan that does not check, or a refusal whose code and
/// message disagree with the planner's.
#[test]
fn plan_json_inputs() {
    drive("plan_json", 22, 20_000, 256, |b| {
        fuzz_cli_cases::plan_json_case(b);
    });
}

/// The template the mutations start from is a valid scenario (else every input is a refusal
/// and the target tests nothing).
#[test]
fn the_template_is_accepted() {
    let sc = Scenario::parse(SCENARIO, Path::new("t.toml")).unwrap();
    assert_eq!(sc.moves.len(), 3);
    fuzz_cli_cases::scenario_check(SCENARIO);
}

fn refused_at(text: &str, key: &str) {
    let e = Scenario::parse(text, Path::new("t.toml")).expect_err("refused");
    assert_eq!(
        (e.kind, e.key.as_str()),
        (ErrorKind::InvalidValue, key),
        "{e}"
    );
    let line = text
        .lines()
        .position(|l| l.starts_with(key.rsplit('.').next().unwrap()))
        .unwrap()
        + 1;
    assert_eq!(e.line, line, "{e}");
}

/// Found by the fuzzer: a payload 1e100 m out (or with 1e100 kg·m² of inertia) passed the
/// check, and the plant could not factor the arm's inertia on the first step. Now beyond the
/// scale of an arm, refused at its key.
#[test]
fn regression_a_payload_beyond_the_scale_of_arms() {
    refused_at(
        &SCENARIO.replace("com = [0.0, 0.0, 0.05]", "com = [0.0, 0.0, 1e100]"),
        "payload.com",
    );
    refused_at(
        &SCENARIO.replace(
            "inertia = [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0]",
            "inertia = [1e100, 1e-3, 1e-3, 0.0, 0.0, 0.0]",
        ),
        "payload.inertia",
    );
    refused_at(
        &SCENARIO.replace("mass = 1.0", "mass = 1e9"),
        "payload.mass",
    );
}

/// Found by the fuzzer: a gear contact at 1e308 Hz passed the check and the plant diverged
/// (positions of 1e300 for ten ticks, then an error); 1 kHz at ζ = 1 did the same. Now refused
/// where the sub-step cannot integrate it.
#[test]
fn regression_a_gear_contact_too_stiff_for_the_sub_step() {
    refused_at(
        &SCENARIO.replace("backlash_frequency = 200.0", "backlash_frequency = 1e308"),
        "plant.backlash_frequency",
    );
    refused_at(
        &SCENARIO.replace("backlash_frequency = 200.0", "backlash_frequency = 1000.0"),
        "plant.backlash_frequency",
    );
    // more sub-steps make it stable again
    let ok = SCENARIO
        .replace("backlash_frequency = 200.0", "backlash_frequency = 1000.0")
        .replace("backlash_substeps = 5", "backlash_substeps = 20");
    fuzz_cli_cases::scenario_check(&ok);
    assert!(Scenario::parse(&ok, Path::new("t.toml")).is_ok());
}
