//! Bad input to the command line, one test per row of `docs/bad_input.md` (the L and F rows):
//! each runs the real binary (or the library reader it calls), asserts the exit code, the typed
//! error (its kind, key, file and line) and the exact text a user sees. Rows marked *fixed*
//! were accepted before issue 10. `BAD_INPUT_PRINT=1 ... -- --nocapture --test-threads 1`
//! prints each row's text instead of comparing it.

use armctl_support::fuzz_cli_cases;

use armctl_cli::plan_json::plan_text;
use armctl_cli::scenario::{ErrorKind, Scenario, ScenarioError};
use fuzz_cli_cases::SCENARIO;
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn shows(row: &str, got: &str, want: &str) {
    if std::env::var_os("BAD_INPUT_PRINT").is_some() {
        println!("ROW {row}\t{got}");
        return;
    }
    assert_eq!(
        got, want,
        "row {row}: the message changed (update docs/bad_input.md)"
    );
}

fn armctl(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).trim_end().to_string(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armctl-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `armctl run --check` on `text` written to `s.toml` in a fresh folder: (code, stderr, file).
fn run_check(name: &str, text: &str) -> (i32, String, PathBuf) {
    let dir = tmp(name);
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let (code, _, err) = armctl(&["run", file.to_str().unwrap(), "--check"], "");
    (code, err, file)
}

/// The refusal of `text` through the reader, with the line of the first line of `text` that
/// contains `marker` (the line the error must name).
fn scenario_refusal(text: &str, marker: &str) -> (ScenarioError, usize) {
    let e = Scenario::parse(text, Path::new("s.toml")).expect_err("refused");
    let line = text
        .lines()
        .position(|l| l.contains(marker))
        .expect("marker")
        + 1;
    (e, line)
}

/// The template with `from` replaced by `to` (once, and it must be there).
fn with(from: &str, to: &str) -> String {
    assert!(SCENARIO.contains(from), "{from}");
    SCENARIO.replacen(from, to, 1)
}

// ---------------------------------------------------------------------------------------------
// Scenario files

/// F0 (the sweep). Every number of a scenario that touches every table, replaced in turn by
/// `nan`, `inf` and `-inf`, is refused, naming its line and a key on that line: none is taken
/// silently, clamped, or replaced by a default (catches any setting whose check forgot NaN).
#[test]
fn f00_no_number_of_a_scenario_may_be_nan_or_infinite() {
    let mut checked = 0;
    for (i, j) in number_spans(SCENARIO) {
        for bad in ["nan", "inf", "-inf"] {
            let mut text = SCENARIO.to_string();
            text.replace_range(i..j, bad);
            let line = SCENARIO[..i].matches('\n').count() + 1;
            let key_here = SCENARIO
                .lines()
                .nth(line - 1)
                .unwrap()
                .split('=')
                .next()
                .unwrap()
                .trim()
                .trim_start_matches("[[")
                .trim_start_matches('[')
                .to_string();
            match Scenario::parse(&text, Path::new("s.toml")) {
                Ok(_) => panic!("line {line} ({key_here}) = {bad} was accepted"),
                Err(e) => {
                    assert_eq!(e.line, line, "{bad} on line {line}: {e}");
                    assert!(
                        e.key.contains(&key_here) || key_here.is_empty(),
                        "{bad} on line {line} ({key_here}): {e}"
                    );
                    assert!(
                        matches!(e.kind, ErrorKind::InvalidValue | ErrorKind::WrongType),
                        "{e}"
                    );
                }
            }
            checked += 1;
        }
    }
    eprintln!("{checked} scenario files, each refused at its line");
    assert!(checked > 150, "{checked}");
}

/// The byte ranges of the float and integer literals of `s` outside strings and keys.
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut offset = 0;
    for l in s.split_inclusive('\n') {
        if let Some(eq) = l.find('=') {
            let value = &l[eq + 1..];
            if !value.contains('"') {
                let b = value.as_bytes();
                let mut k = 0;
                while k < b.len() {
                    let starts = b[k].is_ascii_digit()
                        || (b[k] == b'-' && b.get(k + 1).is_some_and(u8::is_ascii_digit));
                    if starts && (k == 0 || !b[k - 1].is_ascii_alphanumeric()) {
                        let e = k
                            + 1
                            + b[k + 1..]
                                .iter()
                                .take_while(|c| {
                                    c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'-')
                                })
                                .count();
                        out.push((offset + eq + 1 + k, offset + eq + 1 + e));
                        k = e;
                    } else {
                        k += 1;
                    }
                }
            }
        }
        offset += l.len();
    }
    out
}

/// F1. Catches a misspelt key ignored (the default used instead).
#[test]
fn f01_unknown_key() {
    let text = with("ease = 0.2", "eas = 0.2");
    let (e, line) = scenario_refusal(&text, "eas = ");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::UnknownKey, "controller.supervisor.eas", line),
        "{e}"
    );
    shows("F1", &e.to_string(), "s.toml:56:1: unknown key: controller.supervisor.eas: unknown field `eas`, expected one of `enabled`, `mode`, `predict`, `action`, `ease`, `min_fraction`, `max_replans`, `replan_latency`, `forbid_overspeed`, `min_samples`, `state_samples`");
}

/// F2. Catches a string where a number goes read as zero.
#[test]
fn f02_wrong_type() {
    let text = with("velocity_noise = 0.2", "velocity_noise = \"high\"");
    let (e, line) = scenario_refusal(&text, "velocity_noise =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::WrongType, "plant.sensors.velocity_noise", line),
        "{e}"
    );
    shows("F2", &e.to_string(), "s.toml:28:18: wrong type: plant.sensors.velocity_noise: invalid type: string \"high\", expected f64");
}

/// F3. Catches a NaN setting taken (a NaN easing would make every replan NaN).
#[test]
fn f03_nan_setting() {
    let text = with("ease = 0.2", "ease = nan");
    let (e, line) = scenario_refusal(&text, "ease = nan");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "controller.supervisor.ease", line),
        "{e}"
    );
    shows(
        "F3",
        &e.to_string(),
        "s.toml:56:8: invalid value: controller.supervisor.ease: NaN must lie in (0, 1)",
    );
}

/// F4. Catches a negative noise level taken as its magnitude.
#[test]
fn f04_negative_noise() {
    let text = with("velocity_noise = 0.2", "velocity_noise = -0.2");
    let (e, line) = scenario_refusal(&text, "velocity_noise =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (
            ErrorKind::InvalidValue,
            "plant.sensors.velocity_noise",
            line
        ),
        "{e}"
    );
    shows("F4", &e.to_string(), "s.toml:28:18: invalid value: plant.sensors.velocity_noise: velocity_noise = -0.2: must be finite and non-negative");
}

/// F5. Catches a start outside the joint's range clamped into it.
#[test]
fn f05_start_outside_the_range() {
    let text = with(
        "start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]",
        "start = [0.0, 0.3, 2.0, 0.0, 0.0, 0.0]",
    );
    let (e, line) = scenario_refusal(&text, "start =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "arm.start[2]", line),
        "{e}"
    );
    shows("F5", &e.to_string(), "s.toml:4:20: invalid value: arm.start[2]: joint 2 (joint3): 2 is outside its range [-3.9269908169872414, 0.7853981633974483]");
}

/// F6. Catches a joint vector of the wrong length padded with zeros.
#[test]
fn f06_joint_vector_of_the_wrong_length() {
    let text = with(
        "max_velocity = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]",
        "max_velocity = [0.5, 0.5]",
    );
    let (e, line) = scenario_refusal(&text, "max_velocity =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::WrongType, "controller.max_velocity", line),
        "{e}"
    );
    shows("F6", &e.to_string(), "s.toml:38:16: wrong type: controller.max_velocity: max_velocity has 2 entries; the arm has 6 joints");
}

/// F7. Catches a move the planner refuses found only when the run reaches it.
#[test]
fn f07_move_outside_the_range() {
    let text = with(
        "target = [0.1, 0.4, -0.3, 0.0, 0.0, 0.0]",
        "target = [0.1, 3.5, -0.3, 0.0, 0.0, 0.0]",
    );
    let (e, line) = scenario_refusal(&text, "target = [0.1, 3.5");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::IllegalMove, "moves[0].target[1]", line),
        "{e}"
    );
    shows("F7", &e.to_string(), "s.toml:74:16: illegal move: moves[0].target[1]: the planner refuses it (out_of_reach): joint 1: target position 3.5 is outside the range [-0.17453292519943295, 3.3161255787892263]");
}

/// F8. Catches an arrival velocity above the limit clamped.
#[test]
fn f08_arrival_velocity_above_the_limit() {
    let text = with(
        "velocity = [0.05, 0.0, 0.0, 0.0, 0.0, 0.0]",
        "velocity = [0.9, 0.0, 0.0, 0.0, 0.0, 0.0]",
    );
    let (e, line) = scenario_refusal(&text, "velocity = [0.9");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::IllegalMove, "moves[0].velocity[0]", line),
        "{e}"
    );
    shows("F8", &e.to_string(), "s.toml:75:13: illegal move: moves[0].velocity[0]: the planner refuses it (out_of_reach): joint 0: target velocity 0.9 exceeds the velocity limit 0.5");
}

/// F9. Catches a quaternion that is no rotation normalised silently.
#[test]
fn f09_quaternion_not_of_norm_one() {
    let text = with("rpy = [0.0, 1.5, 0.0]", "quaternion = [1.0, 1.0, 0.0, 0.0]");
    let (e, line) = scenario_refusal(&text, "quaternion =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "moves[2].pose.quaternion", line),
        "{e}"
    );
    shows("F9", &e.to_string(), "s.toml:84:51: invalid value: moves[2].pose.quaternion: norm 1.4142135623730951: a rotation's quaternion has norm 1");
}

/// F10. Catches a change timed after the run's end dropped silently.
#[test]
fn f10_change_after_the_end() {
    let text = with("at = 1.5", "at = 5.0");
    let (e, line) = scenario_refusal(&text, "at = 5.0");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "changes[1].at", line),
        "{e}"
    );
    shows("F10", &e.to_string(), "s.toml:91:6: invalid value: changes[1].at: 5 s is after the run's end, run.max_duration = 3 s");
}

/// F11 (*fixed*). Catches a payload beyond the scale of arms accepted by the check (the plant
/// then failed on its first step).
#[test]
fn f11_payload_beyond_the_scale_of_arms() {
    let text = with("com = [0.0, 0.0, 0.05]", "com = [0.0, 0.0, 500.0]");
    let (e, line) = scenario_refusal(&text, "com =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "payload.com", line),
        "{e}"
    );
    shows("F11", &e.to_string(), "s.toml:8:7: invalid value: payload.com: centre of mass = 500: is beyond the scale of an arm (at most 100 m from its frame)");
}

/// F12 (*fixed*). Catches a gear contact the sub-step cannot integrate accepted by the check
/// (the run then diverged).
#[test]
fn f12_gear_contact_too_stiff() {
    let text = with("backlash_frequency = 200.0", "backlash_frequency = 2000.0");
    let (e, line) = scenario_refusal(&text, "backlash_frequency =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "plant.backlash_frequency", line),
        "{e}"
    );
    shows("F12", &e.to_string(), "s.toml:23:22: invalid value: plant.backlash_frequency: backlash_frequency = 2000: the gear contact would not be stable at this sub-step: (2πf·h)² + 4ζ·2πf·h must stay within 2 and ζ·2πf·h within 0.5, h = dt / backlash_substeps; lower backlash_frequency or backlash_damping_ratio, or raise backlash_substeps");
}

/// F17 (*fixed*, found by the fuzzer). Catches a drag of 1e234 N·s²/m² accepted by the check
/// (the run's first step in the tank was NaN).
#[test]
fn f17_drag_beyond_the_scale_of_a_liquid() {
    let text = with("quadratic_drag = 5.0", "quadratic_drag = 2e6");
    let (e, line) = scenario_refusal(&text, "quadratic_drag =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "medium.quadratic_drag", line),
        "{e}"
    );
    shows("F17", &e.to_string(), "s.toml:15:18: invalid value: medium.quadratic_drag: quadratic_drag = 2000000: is beyond the scale of a liquid (at most 1e6)");
}

/// F18 (*fixed*, found by the fuzzer). Catches a drag too strong for the period accepted by
/// the check (the run's first step in the tank was NaN).
#[test]
fn f18_drag_too_strong_for_the_period() {
    let text = with("max = [1.0, 1.0, 0.1]", "max = [1.0, 1.0, 100000]")
        .replace("linear_drag = 2.0", "linear_drag = 331898.9852750438");
    let (e, line) = scenario_refusal(&text, "[medium]");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::InvalidValue, "medium", line),
        "{e}"
    );
    shows("F18", &e.to_string(), "s.toml:11:1: invalid value: medium: joint 4: the water's drag is too strong to hold over a period (dt·λ_max(M⁻¹D) = 2312.869000328263, at most 1.5)");
}

/// F13. Catches a URDF named by the scenario that is not there (a default arm used).
#[test]
fn f13_missing_urdf() {
    let text = with("model = \"vicarm\"", "urdf = \"arm.urdf\"");
    let (e, line) = scenario_refusal(&text, "urdf =");
    assert_eq!(
        (e.kind, e.key.as_str(), e.line),
        (ErrorKind::Io, "arm.urdf", line),
        "{e}"
    );
    shows(
        "F13",
        &e.to_string(),
        "s.toml:3:8: cannot read: arm.urdf: arm.urdf: no such file",
    );
}

/// F14. Catches a file that is not TOML.
#[test]
fn f14_not_toml() {
    let text = with("[plant.sensors]", "[plant.sensors");
    let (e, line) = scenario_refusal(&text, "[plant.sensors");
    assert_eq!((e.kind, e.line), (ErrorKind::Syntax, line), "{e}");
    shows(
        "F14",
        &e.to_string(),
        "s.toml:25:15: not TOML: unclosed table, expected `]`",
    );
}

/// F15. Through the binary: the refusal on stderr with exit code 2, nothing written.
#[test]
fn f15_the_binary_refuses_with_code_2() {
    let (code, err, file) = run_check("f15", &with("ease = 0.2", "ease = 1.5"));
    assert_eq!(code, 2, "{err}");
    shows("F15", &err.replace(&file.display().to_string(), "s.toml"), "armctl: scenario refused: s.toml:56:8: invalid value: controller.supervisor.ease: 1.5 must lie in (0, 1)");
}

/// F16. A scenario file that is not there.
#[test]
fn f16_missing_scenario_file() {
    let (code, _, err) = armctl(&["run", "/no/such/scenario.toml", "--check"], "");
    assert_eq!(code, 2, "{err}");
    shows("F16", &err, "armctl: scenario refused: /no/such/scenario.toml: cannot read: No such file or directory (os error 2)");
}

// ---------------------------------------------------------------------------------------------
// armctl plan

fn plan_refusal(input: &str) -> (u8, Value) {
    let r = plan_text(input).expect_err("refused");
    (r.code, r.body["error"].clone())
}

/// L1. Catches text that is not JSON reported without its line and column.
#[test]
fn l01_plan_not_json() {
    let (code, e) = plan_refusal("{\"position\": [0.0,\n ]}");
    assert_eq!((code, e["kind"].as_str()), (2, Some("invalid_json")), "{e}");
    assert_eq!(
        (e["line"].as_u64(), e["column"].as_u64()),
        (Some(2), Some(2)),
        "{e}"
    );
    shows(
        "L1",
        e["message"].as_str().unwrap(),
        "trailing comma at line 2 column 2",
    );
}

/// L2. Catches vectors of different lengths planned on the shortest.
#[test]
fn l02_plan_lengths_differ() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0, 0.0], "target_position": [1.0], "max_velocity": [1.0, 1.0], "max_acceleration": [1.0, 1.0]}"#,
    );
    assert_eq!(
        (code, e["kind"].as_str(), e["field"].as_str()),
        (2, Some("length"), Some("target_position")),
        "{e}"
    );
    shows(
        "L2",
        e["message"].as_str().unwrap(),
        "target_position has 1 entries, position has 2",
    );
}

/// L3. Catches a missing limit taken as a default.
#[test]
fn l03_plan_missing_key() {
    let (code, e) =
        plan_refusal(r#"{"position": [0.0], "target_position": [1.0], "max_velocity": [1.0]}"#);
    assert_eq!(
        (code, e["kind"].as_str()),
        (2, Some("invalid_problem")),
        "{e}"
    );
    shows(
        "L3",
        e["message"].as_str().unwrap(),
        "missing field `max_acceleration` at line 1 column 68",
    );
}

/// L4. Catches a number JSON cannot hold (1e400) read as infinity and planned.
#[test]
fn l04_plan_number_out_of_range() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0], "target_position": [1e400], "max_velocity": [1.0], "max_acceleration": [1.0]}"#,
    );
    assert_eq!(
        (code, e["kind"].as_str(), e["column"].as_u64()),
        (2, Some("invalid_json"), Some(45)),
        "{e}"
    );
    shows(
        "L4",
        e["message"].as_str().unwrap(),
        "number out of range at line 1 column 45",
    );
}

/// L5. The planner's refusal, with its joint, exit code 1.
#[test]
fn l05_plan_refused_by_the_planner() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0, 0.0], "target_position": [1.0, 1.0], "max_velocity": [1.0, -1.0], "max_acceleration": [1.0, 1.0]}"#,
    );
    assert_eq!(
        (code, e["variant"].as_str(), e["joint"].as_u64()),
        (1, Some("non_positive_limit"), Some(1)),
        "{e}"
    );
    shows(
        "L5",
        e["message"].as_str().unwrap(),
        "joint 1: max_velocity is -1; it must be positive",
    );
}

/// L6. An option that is not one of its names.
#[test]
fn l06_plan_unknown_option_value() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0], "target_position": [1.0], "max_velocity": [1.0], "max_acceleration": [1.0], "options": {"synchronization": "fast"}}"#,
    );
    assert_eq!(
        (code, e["kind"].as_str(), e["field"].as_str()),
        (2, Some("invalid_value"), Some("options.synchronization")),
        "{e}"
    );
    shows(
        "L6",
        e["message"].as_str().unwrap(),
        "options.synchronization is \"fast\"; one of [\"paper\", \"exact\"]",
    );
}

/// L10. A nonzero start acceleration without `max_jerk` (second order has no acceleration
/// state). Catches the acceleration dropped silently.
#[test]
fn l10_plan_acceleration_without_jerk() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0, 0.0], "target_position": [1.0, 1.0], "max_velocity": [1.0, 1.0], "max_acceleration": [1.0, 1.0], "acceleration": [0.0, 0.5]}"#,
    );
    assert_eq!(
        (
            code,
            e["kind"].as_str(),
            e["field"].as_str(),
            e["joint"].as_u64()
        ),
        (2, Some("invalid_value"), Some("acceleration"), Some(1)),
        "{e}"
    );
    shows("L10", e["message"].as_str().unwrap(), "joint 1: acceleration is 0.5; a nonzero acceleration needs max_jerk (a third-order problem)");
}

/// L11. Phase synchronisation asked of a second-order problem. Catches `phase` ignored.
#[test]
fn l11_plan_phase_without_jerk() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0], "target_position": [1.0], "max_velocity": [1.0], "max_acceleration": [1.0], "options": {"phase": true}}"#,
    );
    assert_eq!(
        (code, e["kind"].as_str(), e["field"].as_str()),
        (2, Some("unsupported_option"), Some("options.phase")),
        "{e}"
    );
    shows(
        "L11",
        e["message"].as_str().unwrap(),
        "options.phase is true: phase synchronisation is planned third order (give max_jerk)",
    );
}

/// L12. The paper's policy asked of a waypoint plan, whose sections are exact. Catches the
/// policy ignored (the plan made exact silently).
#[test]
fn l12_plan_waypoints_with_the_papers_policy() {
    let (code, e) = plan_refusal(
        r#"{"position": [0.0], "target_position": [1.0], "max_velocity": [1.0], "max_acceleration": [1.0], "waypoints": [[0.5]], "options": {"synchronization": "paper"}}"#,
    );
    assert_eq!(
        (code, e["kind"].as_str(), e["field"].as_str()),
        (
            2,
            Some("unsupported_option"),
            Some("options.synchronization")
        ),
        "{e}"
    );
    shows("L12", e["message"].as_str().unwrap(), "options.synchronization: \"paper\" is not taken with waypoints (every section is planned exactly, illogical calls allowed)");
}

/// L7. Through the binary: a missing input file, exit code 2, JSON on stderr.
#[test]
fn l07_plan_missing_file() {
    let (code, out, err) = armctl(&["plan", "/no/such/problem.json"], "");
    assert_eq!((code, out.as_str()), (2, ""), "{err}");
    let e: Value = serde_json::from_str(&err).unwrap();
    assert_eq!(e["error"]["kind"], "io");
    shows("L7", &err, "{\"error\":{\"kind\":\"io\",\"message\":\"/no/such/problem.json: No such file or directory (os error 2)\",\"source\":\"input\"}}");
}

// ---------------------------------------------------------------------------------------------
// The other commands

/// L8. A sweep grid that is not numbers.
#[test]
fn l08_sweep_bad_grid() {
    let (code, _, err) = armctl(
        &[
            "sweep",
            "--quiet",
            "--payloads",
            "0,heavy",
            "--csv",
            "/tmp/armctl-bad-sweep.csv",
        ],
        "",
    );
    assert_ne!(code, 0, "{err}");
    shows("L8", &err, "armctl: --payloads: \"heavy\" is not a number");
}

/// L9. A command that does not exist.
#[test]
fn l09_unknown_command() {
    let (code, _, err) = armctl(&["fly"], "");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.starts_with("error: unrecognized subcommand 'fly'"),
        "{err}"
    );
}
