//! One fuzz input of each command-line reader, with its checks: what the cargo-fuzz targets
//! `scenario` and `plan_json` (`fuzz/`) and the stable drivers (the example `fuzz_cli_count` of
//! armctl-cli, the test `fuzz_short`) run. Uses `fuzz_input` and `fuzz_cases` (the core's, for
//! the independent plan check).
//!
//! * [`scenario_case`]: a valid scenario (every table, a pose move, timed changes) mutated by
//!   the bytes — a number replaced by `nan`, `inf`, `-0.0`, 1e308, an integer past u64, a
//!   string, an array; lines deleted, doubled, swapped, keys inserted, the text cut or spliced —
//!   then `Scenario::parse`: a typed refusal naming its file and a line inside it, or a
//!   scenario whose plant and controller build and whose moves a fresh controller at the start
//!   state accepts (what the check promised), then 20 ticks of the closed loop with finite
//!   commands (a step may refuse a drag the start allowed, typed: `SimError::DragTooStiff`).
//! * [`plan_json_case`]: `armctl plan`'s JSON built from the bytes (keys present or missing or
//!   unknown, arrays of any length with nulls, numbers of any size, bad option names, broken
//!   syntax) → a refusal with exit code 1 (then the planner refuses the parsed problem with the
//!   same message) or 2 (then the text is not a problem), or a plan whose JSON is the
//!   planner's, checked independently (`fuzz_cases::check_plan`).
#![allow(dead_code)]

use crate::fuzz_cases::{check_plan, count, Fnv};
use crate::fuzz_input::{mutate_text, Bytes};
use armctl::plan::plan_any_dof;
use armctl_cli::plan_json::{parse_problem, plan_text};
use armctl_cli::scenario::Scenario;
use std::hash::Hasher;
use std::path::Path;

/// The scenario every input starts from: valid, touching every table.
pub const SCENARIO: &str = r#"name = "fuzz"
[arm]
model = "vicarm"
start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]

[payload]
mass = 1.0
com = [0.0, 0.0, 0.05]
inertia = [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0]

[medium]
min = [-1.0, -1.0, -1.0]
max = [1.0, 1.0, 0.1]
linear_drag = 2.0
quadratic_drag = 5.0

[plant]
dt = 0.001
seed = 2
substeps = 1
backlash_substeps = 5
stiction = true
backlash_frequency = 200.0

[plant.sensors]
side = "motor"
encoder_counts = 4000
velocity_noise = 0.2
velocity_noise_floor = 0.001
delay_ticks = 1

[plant.brakes]
enabled = true
release_threshold = 0.5

[controller]
gains = "tuned"
max_velocity = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
alarm_error = [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
acceleration_margin = 0.8
saturation_ticks = 12
stale_after = 0.005

[controller.servo]
integral = "averaged"
integral_horizon = 0.05
smoothing = "velocity_input"
smoothing_memory = 2
velocity = "tachometer"
bumpless_time_constant = 0.02
integral_deadband = 0.0

[controller.supervisor]
enabled = true
action = "replan"
ease = 0.2
min_fraction = 0.1
max_replans = 5
replan_latency = 0.02
min_samples = 10
state_samples = 8

[controller.plan]
synchronization = "paper"
shape = "spread"
daring_fraction = 0.5
reject_illogical = true

[run]
max_duration = 3.0
settle = 0.3

[[moves]]
target = [0.1, 0.4, -0.3, 0.0, 0.0, 0.0]
velocity = [0.05, 0.0, 0.0, 0.0, 0.0, 0.0]

[[moves]]
at = 0.5
target = [0.2, 0.5, -0.2, 0.1, 0.0, 0.0]
label = "second"

[[moves]]
at = 1.0
pose = { position = [0.3, 0.2, 0.3], rpy = [0.0, 1.5, 0.0] }

[[changes]]
at = 0.5
drop_payload = true

[[changes]]
at = 1.5
payload = { mass = 0.5 }
"#;

const VALUES: [&str; 24] = [
    "nan",
    "inf",
    "-inf",
    "-0.0",
    "0",
    "0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "18446744073709551616",
    "-1",
    "0.5",
    "1e100",
    "3.5",
    "-3.5",
    "\"x\"",
    "[]",
    "[0.0]",
    "true",
    "{}",
    "2",
    "100000",
    "1e-9",
    "[nan, 0.0, 0.0, 0.0, 0.0, 0.0]",
];

const KEYS: [&str; 16] = [
    "mass = ",
    "at = ",
    "target = ",
    "velocity = ",
    "dt = ",
    "seed = ",
    "ease = ",
    "stale_after = ",
    "max_torque = ",
    "label = ",
    "drop_payload = ",
    "urdf = ",
    "tip_link = ",
    "quaternion = ",
    "rpy = ",
    "unknown = ",
];

/// The scenario text of one input: [`SCENARIO`] with 1 ..= 4 mutations.
pub fn scenario_text(b: &mut Bytes) -> String {
    mutate_text(
        b,
        SCENARIO,
        &VALUES,
        &KEYS,
        &['[', ']', '{', '}', '=', '"', '\n', '#', '.', ',', 'é'],
    )
}

/// One scenario input (see the module doc).
pub fn scenario_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    let text = scenario_text(&mut b);
    scenario_check(&text)
}

/// The checks of one scenario text.
pub fn scenario_check(text: &str) -> u64 {
    let path = Path::new("/nonexistent/fuzz/scenario.toml");
    let mut h = Fnv::default();
    match Scenario::parse(text, path) {
        Ok(sc) => {
            count(true);
            let mut plant = sc
                .plant()
                .unwrap_or_else(|e| panic!("a checked scenario's plant fails: {e}\n{text}"));
            let mut ctl = sc
                .controller()
                .unwrap_or_else(|e| panic!("a checked scenario's controller fails: {e}\n{text}"));
            assert!(!sc.moves.is_empty());
            let n = sc.arm.dof();
            for m in &sc.moves {
                assert!(
                    m.planned_time_to_go.is_finite() && m.planned_time_to_go >= 0.0,
                    "{}: time-to-go {}",
                    m.label,
                    m.planned_time_to_go
                );
                assert_eq!(m.motion.position.len(), n);
                for (j, (q, jt)) in m.motion.position.iter().zip(sc.arm.joints()).enumerate() {
                    assert!(
                        q.is_finite() && *q >= jt.min_position && *q <= jt.max_position,
                        "{}: joint {j} target {q}",
                        m.label
                    );
                }
                assert!(m.motion.at.is_finite() && m.motion.at >= 0.0);
            }
            // what the check promised: the moves, queued in order at the start, are accepted
            let m0 = plant.measure();
            ctl.update(0.0, &m0).unwrap();
            for m in &sc.moves {
                let acc = ctl
                    .move_to(&m.motion.position, m.motion.velocity.as_deref())
                    .unwrap_or_else(|e| {
                        panic!("{}: a checked move is refused: {e}\n{text}", m.label)
                    });
                h.write_u64(acc.trajectory.duration().to_bits());
            }
            for _ in 0..20 {
                // the one refusal a checked scenario may still meet as it runs: a drag that
                // the start allowed and a pose or speed later makes too strong to hold over a
                // period (the plant integrates it explicitly); typed, and the state kept
                let before = *plant.state();
                match plant.step(ctl.last_command()) {
                    Ok(()) => {}
                    Err(armctl::sim::SimError::DragTooStiff { .. }) => {
                        assert_eq!(*plant.state(), before, "a refused step changed the state");
                        h.write_u8(0xD0);
                        break;
                    }
                    Err(e) => panic!("a checked scenario's plant refuses a step: {e}\n{text}"),
                }
                let t = plant.state().time;
                let tau = ctl.update(t, &plant.measure()).unwrap();
                assert!(tau.iter().all(|u| u.is_finite()), "command {tau:?}");
                h.write_u64(tau[1].to_bits());
            }
        }
        Err(e) => {
            count(false);
            assert_eq!(e.file, path);
            let lines = text.lines().count() + 1;
            assert!(e.line <= lines.max(1), "line {} of {lines}: {e}", e.line);
            assert!(!e.reason.is_empty() && !e.to_string().is_empty());
            h.write(e.key.as_bytes());
            h.write_usize(e.line);
        }
    }
    h.finish()
}

/// A JSON number in [lo, hi], or (`wild`, 1 in 16) any number or what stands for one that
/// JSON cannot hold.
fn json_number(b: &mut Bytes, lo: f64, hi: f64, wild: bool) -> String {
    let x = if wild {
        b.f64_in(lo, hi)
    } else {
        lo + (hi - lo) * b.unit()
    };
    if x.is_finite() {
        format!("{x:?}")
    } else {
        ["null", "1e400", "-1e400", "\"nan\"", "NaN", "Infinity"][b.below(6)].to_string()
    }
}

/// `armctl plan`'s JSON for one input.
pub fn plan_json_text(b: &mut Bytes) -> String {
    // (past the end of the bytes every read is 0: zeros choose the plain paths)
    let n = match b.u8() % 16 {
        14 => 0,
        15 => 13,
        k => 1 + k as usize % 7,
    };
    let fields: [(&str, f64, f64); 10] = [
        ("position", -3.0, 3.0),
        ("velocity", -1.0, 1.0),
        ("target_position", -3.0, 3.0),
        ("target_velocity", -0.5, 0.5),
        ("max_velocity", 0.01, 5.0),
        ("max_acceleration", 0.01, 50.0),
        ("min_position", -4.0, -3.0),
        ("max_position", 3.0, 4.0),
        // per-direction lower limits (a target velocity below one is a refusal to check too)
        ("min_velocity", -5.0, -0.01),
        ("min_acceleration", -50.0, -0.01),
    ];
    let present = b.u8();
    let present_lower = b.u8();
    // 1 in 4 problems has wild numbers
    let wild = b.u8() % 4 == 3;
    let mut parts = Vec::new();
    for (k, (name, lo, hi)) in fields.iter().enumerate() {
        // the four required keys are there 31 in 32; the rest half the time
        let there = if k == 0 || k == 2 || k == 4 || k == 5 {
            b.u8() % 32 != 31
        } else if k >= 8 {
            present_lower & (1 << (k - 8)) != 0
        } else {
            present & (1 << k) != 0
        };
        if !there {
            continue;
        }
        let len = if b.u8() % 16 == 15 { b.below(14) } else { n };
        let items: Vec<String> = (0..len)
            .map(|_| {
                if (k == 6 || k == 7) && b.u8() % 4 == 3 {
                    "null".to_string()
                } else {
                    json_number(b, *lo, *hi, wild)
                }
            })
            .collect();
        parts.push(format!("\"{name}\": [{}]", items.join(", ")));
    }
    if b.u8() % 4 == 3 {
        let mut o = Vec::new();
        let f = b.u8();
        if f & 1 != 0 {
            o.push(format!(
                "\"synchronization\": \"{}\"",
                ["paper", "exact", "fast"][b.below(3)]
            ));
        }
        if f & 2 != 0 {
            o.push(format!(
                "\"shape\": \"{}\"",
                ["spread", "trapezoid", "s"][b.below(3)]
            ));
        }
        if f & 4 != 0 {
            o.push(format!(
                "\"daring_fraction\": {}",
                json_number(b, 0.0, 1.0, true)
            ));
        }
        if f & 8 != 0 {
            o.push(format!(
                "\"reject_illogical\": {}",
                ["true", "false", "1"][b.below(3)]
            ));
        }
        if f & 16 != 0 {
            o.push(format!(
                "\"forbid_overspeed\": {}",
                ["true", "false", "null"][b.below(3)]
            ));
        }
        if f & 0xE0 == 0xE0 {
            o.push("\"speed\": 1".to_string());
        }
        parts.push(format!("\"options\": {{{}}}", o.join(", ")));
    }
    if b.u8() % 32 == 31 {
        parts.push("\"extra\": 0".to_string());
    }
    let mut s = format!("{{{}}}", parts.join(", "));
    // sometimes broken text
    if b.u8() % 16 == 15 {
        let k = b.below(s.len() + 1);
        match b.u8() % 3 {
            0 => s.truncate(k),
            1 => s.insert(k, ['{', ']', ',', '"', ':'][b.below(5)]),
            _ => {
                if k < s.len() {
                    s.remove(k);
                }
            }
        }
    }
    s
}

/// One `armctl plan` input (see the module doc).
pub fn plan_json_case(bytes: &[u8]) -> u64 {
    let mut b = Bytes::new(bytes);
    let text = plan_json_text(&mut b);
    plan_json_check(&text)
}

/// The checks of one `armctl plan` text.
pub fn plan_json_check(text: &str) -> u64 {
    let mut h = Fnv::default();
    match plan_text(text) {
        Ok(v) => {
            count(true);
            let (p, o) = parse_problem(text).expect("planned, so parsed");
            let tr = plan_any_dof(&p, &o).expect("planned");
            check_plan(&p, &tr).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(v["duration"].as_f64(), Some(tr.duration()), "{text}");
            let joints = v["joints"].as_array().expect("joints");
            assert_eq!(joints.len(), p.dof);
            for (j, jv) in joints.iter().enumerate() {
                assert_eq!(jv["final_position"].as_f64(), Some(p.target_position[j]));
                for s in jv["segments"].as_array().expect("segments") {
                    for k in [
                        "start_time",
                        "duration",
                        "position",
                        "velocity",
                        "acceleration",
                    ] {
                        assert!(
                            s[k].as_f64().is_some_and(f64::is_finite),
                            "joint {j}: segment {k} is {}",
                            s[k]
                        );
                    }
                }
            }
            let out = serde_json::to_string(&v).unwrap();
            h.write(out.as_bytes());
        }
        Err(r) => {
            count(false);
            if std::env::var_os("FUZZ_TRACE").is_some() {
                eprintln!(
                    "refused: {} {} {} {}",
                    r.body["error"]["kind"],
                    r.body["error"]["variant"],
                    r.body["error"]["field"],
                    if r.body["error"]["kind"] == "invalid_problem" {
                        r.message()
                    } else {
                        ""
                    }
                );
            }
            assert!(!r.message().is_empty(), "{r}");
            match r.code {
                1 => {
                    assert_eq!(r.body["error"]["source"], "planner");
                    match parse_problem(text) {
                        Ok((p, o)) => {
                            let e = plan_any_dof(&p, &o)
                                .expect_err("refused, so the planner refuses it");
                            assert_eq!(r.message(), e.to_string());
                        }
                        // too many joints: the planner's refusal, from the parser
                        Err(r2) => assert_eq!(r2, r),
                    }
                }
                2 => {
                    assert_eq!(r.body["error"]["source"], "input");
                    assert!(parse_problem(text).is_err());
                }
                c => panic!("exit code {c}: {r}"),
            }
            h.write_u8(r.code);
            h.write(r.message().as_bytes());
        }
    }
    h.finish()
}
