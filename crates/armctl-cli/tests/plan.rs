//! `armctl plan`: a plan whose JSON segments, integrated from the start state, arrive at the
//! target at the duration within the limits; every kind of refusal as JSON on stderr with its
//! exit code.

use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Runs `armctl plan` on `input` through stdin: (exit code, stdout JSON, stderr JSON).
fn plan(input: &str) -> (i32, Value, Value) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .arg("plan")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let parse = |b: &[u8]| {
        if b.is_empty() {
            Value::Null
        } else {
            serde_json::from_slice(b)
                .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(b)))
        }
    };
    (
        out.status.code().unwrap(),
        parse(&out.stdout),
        parse(&out.stderr),
    )
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn arr(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

/// Integrates each joint's segments from the problem's start state (independently of the
/// planner's own sampling) and checks: each segment starts where the last one ended, the
/// durations add up to the plan's, the end is the target (and the target velocity where the
/// joint was not relaxed, else the final velocity it reports), and no segment passes the
/// velocity or acceleration limit.
fn check_plan(problem: &Value, out: &Value) {
    let n = problem["position"].as_array().unwrap().len();
    let zeros = json!(vec![0.0; n]);
    let p0 = arr(&problem["position"]);
    let v0 = arr(problem.get("velocity").unwrap_or(&zeros));
    let pf = arr(&problem["target_position"]);
    let vf = arr(problem.get("target_velocity").unwrap_or(&zeros));
    let vmax = arr(&problem["max_velocity"]);
    let amax = arr(&problem["max_acceleration"]);
    let duration = f(&out["duration"]);
    let joints = out["joints"].as_array().unwrap();
    assert_eq!(joints.len(), n);
    for (j, jo) in joints.iter().enumerate() {
        assert_eq!(jo["joint"], j);
        let (mut p, mut v, mut t) = (p0[j], v0[j], 0.0);
        let segs = jo["segments"].as_array().unwrap();
        assert!(!segs.is_empty() || (pf[j] == p0[j] && v0[j] == 0.0));
        for s in segs {
            let (st, d, sp, sv, a) = (
                f(&s["start_time"]),
                f(&s["duration"]),
                f(&s["position"]),
                f(&s["velocity"]),
                f(&s["acceleration"]),
            );
            assert!(
                (st - t).abs() < 1e-12 && d >= 0.0,
                "joint {j}: segment at {st}, expected {t}"
            );
            assert!(
                (sp - p).abs() < 1e-9 && (sv - v).abs() < 1e-9,
                "joint {j}: segment starts at ({sp}, {sv}), integration at ({p}, {v})"
            );
            assert!(
                a.abs() <= amax[j] * (1.0 + 1e-9),
                "joint {j}: acceleration {a} beyond {}",
                amax[j]
            );
            p += v * d + 0.5 * a * d * d;
            v += a * d;
            t += d;
            assert!(
                v.abs() <= vmax[j].max(v0[j].abs()) * (1.0 + 1e-9) + 1e-12,
                "joint {j}: velocity {v} beyond {}",
                vmax[j]
            );
        }
        assert!(
            (t - duration).abs() < 1e-9,
            "joint {j}: segments last {t} s, the plan {duration} s"
        );
        assert!(
            (p - pf[j]).abs() < 1e-8,
            "joint {j}: ends at {p}, target {}",
            pf[j]
        );
        assert!((p - f(&jo["final_position"])).abs() < 1e-8);
        assert!(
            (v - f(&jo["final_velocity"])).abs() < 1e-8,
            "joint {j}: ends at {v} rad/s, reports {}",
            jo["final_velocity"]
        );
        if jo["relaxed"] == false {
            assert!(
                (v - vf[j]).abs() < 1e-8,
                "joint {j}: not relaxed but ends at {v}, asked {}",
                vf[j]
            );
        }
        assert!(f(&jo["min_duration"]) <= duration + 1e-12);
    }
}

#[test]
fn a_plan_integrates_to_its_target() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/plan/three_joints.json"),
    )
    .unwrap();
    let problem: Value = serde_json::from_str(&text).unwrap();
    let (code, out, err) = plan(&text);
    assert_eq!(code, 0, "{err}");
    check_plan(&problem, &out);
    // the demo's move: joint 2 must give up final velocity under the paper's policy, in 0.934 s
    assert!(
        (f(&out["duration"]) - 0.9342).abs() < 1e-4,
        "{}",
        out["duration"]
    );
    assert_eq!(out["joints"][2]["relaxed"], true);
    assert_eq!(out["joints"][0]["relaxed"], false);
    // the Exact policy keeps every final velocity
    let mut exact = problem.clone();
    exact["options"]["synchronization"] = json!("exact");
    let (code, out, _) = plan(&exact.to_string());
    assert_eq!(code, 0);
    check_plan(&exact, &out);
    assert!(out["joints"]
        .as_array()
        .unwrap()
        .iter()
        .all(|j| j["relaxed"] == false));
    // a start faster than the limit, the trapezoid shape, six joints
    let p = json!({
        "position": [0.0, 1.0, -1.0, 0.5, 0.0, 2.0],
        "velocity": [1.5, 0.0, 0.2, -0.3, 0.0, 0.0],
        "target_position": [1.0, -0.5, -0.2, 0.5, 0.01, 2.5],
        "target_velocity": [0.2, 0.0, 0.1, 0.0, 0.0, 0.3],
        "max_velocity": [1.0, 1.2, 0.8, 2.0, 1.0, 1.0],
        "max_acceleration": [2.0, 1.5, 3.0, 1.0, 1.0, 2.0],
        "min_position": [null, -3.0, null, null, null, null],
        "options": {"shape": "trapezoid"}
    });
    let (code, out, err) = plan(&p.to_string());
    assert_eq!(code, 0, "{err}");
    check_plan(&p, &out);
    assert_eq!(out["units"]["time"], "s");
}

fn refusal(input: &Value) -> (i32, Value) {
    let (code, out, err) = plan(&input.to_string());
    assert_eq!(out, Value::Null, "a refusal prints no plan");
    (code, err["error"].clone())
}

fn one(p: f64, t: f64, vmax: f64, amax: f64) -> Value {
    json!({"position": [p], "target_position": [t], "max_velocity": [vmax], "max_acceleration": [amax]})
}

/// Each of the planner's refusals that JSON input can reach: its class, its variant, the joint
/// and the numbers, exit code 1 (catches a refusal printed as text, or on stdout, or with exit 0).
#[test]
fn each_planner_refusal_is_json_on_stderr() {
    let with = |mut v: Value, k: &str, x: Value| {
        v[k] = x;
        v
    };
    let two = json!({"position": [0.0, 0.0], "target_position": [0.5, 0.5], "max_velocity": [1.0, 1.0], "max_acceleration": [1.0, 1.0]});
    let cases: Vec<(Value, &str, &str, Value)> = vec![
        (
            json!({"position": [], "target_position": [], "max_velocity": [], "max_acceleration": []}),
            "invalid_input",
            "no_joints",
            json!(0),
        ),
        (
            json!({"position": vec![0.0; 13], "target_position": vec![0.0; 13], "max_velocity": vec![1.0; 13], "max_acceleration": vec![1.0; 13]}),
            "invalid_input",
            "too_many_joints",
            json!(12),
        ),
        (
            with(two.clone(), "max_velocity", json!([1.0, 0.0])),
            "invalid_input",
            "non_positive_limit",
            json!(1),
        ),
        (
            with(
                with(two.clone(), "min_position", json!([1.0, null])),
                "max_position",
                json!([0.0, null]),
            ),
            "invalid_input",
            "empty_range",
            json!(0),
        ),
        (
            with(two.clone(), "max_position", json!([null, 0.4])),
            "out_of_reach",
            "target_out_of_range",
            json!(1),
        ),
        (
            with(two.clone(), "target_velocity", json!([2.0, 0.0])),
            "out_of_reach",
            "target_velocity_out_of_reach",
            json!(0),
        ),
        // 1 rad/s towards a bound 0.2 rad away at 1 rad/s²: the brake alone carries it 0.5 rad
        (
            with(
                with(one(0.0, 0.1, 2.0, 1.0), "velocity", json!([1.0])),
                "max_position",
                json!([0.2]),
            ),
            "out_of_reach",
            "path_out_of_range",
            json!(0),
        ),
        (
            with(two.clone(), "target_velocity", json!([0.0, -0.5])),
            "illogical",
            "illogical",
            json!(1),
        ),
        (
            with(two.clone(), "options", json!({"daring_fraction": 0.0})),
            "invalid_input",
            "invalid_option",
            Value::Null,
        ),
        (
            one(1e101, 0.0, 1.0, 1.0),
            "invalid_input",
            "out_of_scale",
            json!(0),
        ),
        (
            one(0.0, 1e90, 1e-20, 1.0),
            "out_of_reach",
            "duration_overflow",
            json!(0),
        ),
    ];
    for (input, kind, variant, joint) in cases {
        let (code, e) = refusal(&input);
        assert_eq!(code, 1, "{variant}: {e}");
        assert_eq!(e["source"], "planner", "{variant}: {e}");
        assert_eq!(e["kind"], kind, "{variant}: {e}");
        assert_eq!(e["variant"], variant, "{e}");
        assert_eq!(e["joint"], joint, "{variant}: {e}");
        assert!(e["message"].as_str().unwrap().len() > 10, "{e}");
    }
    // the numbers come along
    let (_, e) = refusal(&with(two.clone(), "max_position", json!([null, 0.4])));
    assert_eq!((f(&e["value"]), f(&e["max"])), (0.5, 0.4));
    assert_eq!(e["min"], Value::Null, "an unbounded side is null");
}

/// Input that is not a problem: exit code 2, source "input" (catches a parse error reported as
/// a planner refusal, a length mismatch that panics).
#[test]
fn bad_input_is_json_on_stderr() {
    let cases: Vec<(&str, &str)> = vec![
        ("{\"position\": [0.0,", "invalid_json"),
        ("{\"position\": [0.0], \"target_position\": [1.0], \"max_velocity\": [1.0], \"max_acceleration\": [1.0], \"speed\": 3}", "invalid_problem"),
        ("{\"position\": [0.0], \"target_position\": [1.0], \"max_velocity\": [1.0]}", "invalid_problem"),
        ("{\"position\": [0.0], \"target_position\": [1.0, 2.0], \"max_velocity\": [1.0], \"max_acceleration\": [1.0]}", "length"),
        ("{\"position\": [0.0], \"target_position\": [1.0], \"max_velocity\": [1.0], \"max_acceleration\": [1.0], \"options\": {\"shape\": \"round\"}}", "invalid_value"),
    ];
    for (input, kind) in cases {
        let (code, out, err) = plan(input);
        assert_eq!(code, 2, "{input}: {err}");
        assert_eq!(out, Value::Null);
        assert_eq!(err["error"]["source"], "input", "{input}: {err}");
        assert_eq!(err["error"]["kind"], kind, "{input}: {err}");
    }
    let (code, _, err) = plan("{\"position\": [0.0], \"target_position\": [1.0, 2.0], \"max_velocity\": [1.0], \"max_acceleration\": [1.0]}");
    assert_eq!(code, 2);
    assert_eq!(err["error"]["field"], "target_position");
    // a file that is not there
    let out = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .args(["plan", "/no/such/problem.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(e["error"]["kind"], "io");
}

/// Per-direction limits through the JSON: a backward move whose lower limits are far smaller
/// than the upper ones takes the closed-form time of those lower limits (coast at vmin = −0.5,
/// start at amin = −0.25 s⁻², stop at amax = 2), and a lower limit that is not negative is the
/// planner's refusal naming it. Catches `min_velocity`/`min_acceleration` read but not passed
/// to the planner, or the refusal variant missing from the JSON.
#[test]
fn per_direction_limits() {
    let problem = json!({"position": [0.0], "target_position": [-4.0], "max_velocity": [3.0], "max_acceleration": [2.0],
        "min_velocity": [-0.5], "min_acceleration": [-0.25], "options": {"synchronization": "exact"}});
    let (code, out, _) = plan(&problem.to_string());
    assert_eq!(code, 0, "{out}");
    // start: 0.5/0.25 = 2 s over 0.5 rad; stop: 0.25 s over 0.0625 rad; coast the rest at 0.5
    let want = 2.0 + 0.25 + (4.0 - 0.5 - 0.0625) / 0.5;
    assert!(
        (f(&out["duration"]) - want).abs() < 1e-12,
        "{} vs {want}",
        out["duration"]
    );
    let mut v: f64 = 0.0;
    for s in out["joints"][0]["segments"].as_array().unwrap() {
        let a = f(&s["acceleration"]);
        assert!(
            (-0.25 * (1.0 + 1e-12)..=2.0 * (1.0 + 1e-12)).contains(&a),
            "{a}"
        );
        v += a * f(&s["duration"]);
        assert!(v >= -0.5 * (1.0 + 1e-12), "{v}");
    }
    let bad = json!({"position": [0.0], "target_position": [1.0], "max_velocity": [1.0], "max_acceleration": [1.0], "min_acceleration": [0.5]});
    let (code, _, err) = plan(&bad.to_string());
    assert_eq!(code, 1);
    assert_eq!(err["error"]["variant"], "non_negative_limit", "{err}");
    assert_eq!(err["error"]["quantity"], "min_acceleration", "{err}");
    assert_eq!(err["error"]["joint"], 0, "{err}");
}

// ---------------------------------------------------------------------------------------------
// third order (`max_jerk`)

/// Integrates each joint's third-order rows `[start_time, position, velocity, acceleration,
/// jerk]` exactly (a cubic from each row to the next row's start time, the last to the joint's
/// duration) from the problem's start state, independently of the planner's sampling, and
/// checks: each row starts where the integration is, the rows end at the plan's duration on the
/// target position (and on the target velocity and acceleration where the joint is not
/// relaxed), on the final state reported, within the limits.
fn check_jerk_plan(problem: &Value, out: &Value) {
    assert_eq!(out["order"], 3, "{out}");
    let n = problem["position"].as_array().unwrap().len();
    let zeros = json!(vec![0.0; n]);
    let get = |k: &str| arr(problem.get(k).unwrap_or(&zeros));
    let (p0, v0, a0) = (get("position"), get("velocity"), get("acceleration"));
    let (pf, vf, af) = (
        get("target_position"),
        get("target_velocity"),
        get("target_acceleration"),
    );
    let (vmax, amax, jmax) = (
        get("max_velocity"),
        get("max_acceleration"),
        get("max_jerk"),
    );
    let duration = f(&out["duration"]);
    let joints = out["joints"].as_array().unwrap();
    assert_eq!(joints.len(), n);
    for (i, jo) in joints.iter().enumerate() {
        assert_eq!(jo["joint"], i);
        let end_time = f(&jo["duration"]);
        assert!(
            (end_time - duration).abs() < 1e-12,
            "joint {i}: lasts {end_time}, the plan {duration}"
        );
        let rows: Vec<Vec<f64>> = jo["segments"].as_array().unwrap().iter().map(arr).collect();
        let (mut p, mut v, mut a, mut t) = (p0[i], v0[i], a0[i], 0.0);
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), 5, "joint {i}: row {r:?}");
            let (st, sp, sv, sa, jk) = (r[0], r[1], r[2], r[3], r[4]);
            assert!(
                (st - t).abs() < 1e-12,
                "joint {i}: row {k} at {st}, expected {t}"
            );
            assert!(
                (sp - p).abs() < 1e-9 && (sv - v).abs() < 1e-9 && (sa - a).abs() < 1e-9,
                "joint {i}: row {k} starts at ({sp}, {sv}, {sa}), integration at ({p}, {v}, {a})"
            );
            assert!(
                jk.abs() <= jmax[i] * (1.0 + 1e-12),
                "joint {i}: jerk {jk} beyond {}",
                jmax[i]
            );
            let next = rows.get(k + 1).map_or(end_time, |n| n[0]);
            let d = next - st;
            assert!(d > 0.0, "joint {i}: row {k} lasts {d}");
            p = sp + sv * d + sa * d * d / 2.0 + jk * d * d * d / 6.0;
            v = sv + sa * d + jk * d * d / 2.0;
            a = sa + jk * d;
            t = next;
            assert!(
                a.abs() <= amax[i] * (1.0 + 1e-9) + 1e-12,
                "joint {i}: acceleration {a} beyond {}",
                amax[i]
            );
            assert!(
                v.abs() <= vmax[i] * (1.0 + 1e-9) + 1e-12,
                "joint {i}: velocity {v} beyond {}",
                vmax[i]
            );
        }
        assert!(
            (t - duration).abs() < 1e-12,
            "joint {i}: rows last {t} s, the plan {duration} s"
        );
        assert!(
            (p - pf[i]).abs() < 1e-9,
            "joint {i}: ends at {p}, target {}",
            pf[i]
        );
        let reported = (
            f(&jo["final_position"]),
            f(&jo["final_velocity"]),
            f(&jo["final_acceleration"]),
        );
        assert!(
            (p - reported.0).abs() < 1e-9
                && (v - reported.1).abs() < 1e-9
                && (a - reported.2).abs() < 1e-9,
            "joint {i}: ends at ({p}, {v}, {a}), reports {reported:?}"
        );
        if jo["relaxed"] == false {
            assert!(
                (v - vf[i]).abs() < 1e-9 && (a - af[i]).abs() < 1e-9,
                "joint {i}: not relaxed but ends at ({v}, {a}), asked ({}, {})",
                vf[i],
                af[i]
            );
        }
        assert!(f(&jo["min_duration"]) <= duration + 1e-12);
        assert!(jo["blocked_intervals"].is_array(), "{jo}");
    }
}

/// Rest to rest over d = 0.3 rad with j = 2 rad/s³ and limits far away (100): the jerk-only
/// profile +j, −j, +j (the two middle quarter pieces are one row) of the closed-form time
/// T = 4·(d/(2j))^(1/3), switching at T/4 and 3T/4, its rows integrating to the target.
/// Catches `max_jerk` ignored (a second-order plan: order 2, T = 2·√(d/a)), a second-order
/// planner's segments relabelled, the jerk column or the start times wrong (the integration
/// misses the target), the acceleration columns swapped with velocity.
#[test]
fn third_order_rest_to_rest_is_the_closed_form() {
    let (d, j): (f64, f64) = (0.3, 2.0);
    let problem = json!({"position": [0.0], "target_position": [d], "max_velocity": [100.0], "max_acceleration": [100.0], "max_jerk": [j]});
    let (code, out, err) = plan(&problem.to_string());
    assert_eq!(code, 0, "{err}");
    assert_eq!(out["order"], 3, "{out}");
    let t = 4.0 * (d / (2.0 * j)).cbrt();
    assert!(
        (f(&out["duration"]) - t).abs() < 1e-12 * t,
        "{} vs {t}",
        out["duration"]
    );
    let jo = &out["joints"][0];
    assert!((f(&jo["min_duration"]) - t).abs() < 1e-12 * t);
    let rows: Vec<Vec<f64>> = jo["segments"].as_array().unwrap().iter().map(arr).collect();
    let jerks: Vec<f64> = rows.iter().map(|r| r[4]).collect();
    assert_eq!(jerks.len(), 3, "{jerks:?}");
    for (got, want) in jerks.iter().zip([j, -j, j]) {
        assert!((got - want).abs() < 1e-12, "{jerks:?}");
    }
    for (r, want) in rows.iter().zip([0.0, t / 4.0, 3.0 * t / 4.0]) {
        assert!(
            (r[0] - want).abs() < 1e-12,
            "row at {}, closed form {want}",
            r[0]
        );
    }
    // at T/4: position j·(T/4)³/6 = d/12, velocity j·(T/4)²/2, the peak acceleration j·T/4
    let q = t / 4.0;
    assert!(
        (rows[1][1] - d / 12.0).abs() < 1e-12
            && (rows[1][2] - j * q * q / 2.0).abs() < 1e-12
            && (rows[1][3] - j * q).abs() < 1e-12,
        "{:?}",
        rows[1]
    );
    assert_eq!(jo["blocked_intervals"], json!([]));
    check_jerk_plan(&problem, &out);
    // the same move without max_jerk is second order, and says so
    let mut second = problem.clone();
    second.as_object_mut().unwrap().remove("max_jerk");
    let (code, out2, _) = plan(&second.to_string());
    assert_eq!((code, out2["order"].clone()), (0, json!(2)));
    check_plan(&second, &out2);
}

/// `"phase": true`: two joints from rest to rest with displacements 0.3 and −0.6 rad, the second
/// with twice the first's limits, follow the straight line (the second's position always −2×
/// the first's displacement from its start) in the one-joint closed form's time, and say so.
/// Catches the option dropped (time synchronisation puts the first joint off the line: its own
/// rest-to-rest profile is not a scaled copy), or accepted without `max_jerk`.
#[test]
fn phase_synchronisation_from_json() {
    let (d, j): (f64, f64) = (0.3, 2.0);
    let problem = json!({"position": [0.0, 1.0], "target_position": [d, 1.0 - 2.0 * d], "max_velocity": [100.0, 100.0], "max_acceleration": [100.0, 100.0], "max_jerk": [j, 1.5 * j], "options": {"synchronization": "exact", "phase": true}});
    let (code, out, err) = plan(&problem.to_string());
    assert_eq!(code, 0, "{err}");
    assert_eq!(out["phase_synchronized"], json!(true), "{out}");
    // the line: s from 0 to 1 with jerk limit min(2/0.3, 3/0.6) = 5 per unit: T = 4·(1/(2·5))^(1/3)
    let t = 4.0 * (1.0 / (2.0 * 5.0f64)).cbrt();
    assert!(
        (f(&out["duration"]) - t).abs() < 1e-12 * t,
        "{} vs {t}",
        out["duration"]
    );
    let rows = |k: usize| -> Vec<Vec<f64>> {
        out["joints"][k]["segments"]
            .as_array()
            .unwrap()
            .iter()
            .map(arr)
            .collect()
    };
    let (a, b) = (rows(0), rows(1));
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(&b) {
        assert!(
            (ra[0] - rb[0]).abs() < 1e-15
                && (rb[1] - 1.0 + 2.0 * ra[1]).abs() < 1e-12
                && (rb[4] + 2.0 * ra[4]).abs() < 1e-9,
            "{ra:?} {rb:?}"
        );
    }
    check_jerk_plan(&problem, &out);
    let mut plain = problem.clone();
    plain["options"]["phase"] = json!(false);
    let (_, out2, _) = plan(&plain.to_string());
    assert_eq!(out2["phase_synchronized"], json!(false));
    let mut second = problem.clone();
    second.as_object_mut().unwrap().remove("max_jerk");
    let (code, _, err) = plan(&second.to_string());
    assert_eq!(
        (code, err["error"]["field"].clone()),
        (2, json!("options.phase")),
        "{err}"
    );
}

/// Waypoints from JSON, both orders: every waypoint is passed at its time (the section that
/// ends there ends on it, the next starts from it), the sections run back to back and the
/// last ends on the target; third order reports the pass-through accelerations and each
/// section starts with the acceleration the last ended with. Catches the waypoints dropped (a
/// single plan), sections out of order or not chained, and the options the sections cannot
/// take accepted silently.
#[test]
fn waypoints_from_json() {
    for third in [false, true] {
        let mut problem = json!({"position": [0.0, 0.0], "target_position": [1.0, -0.5], "max_velocity": [1.0, 1.0], "max_acceleration": [2.0, 2.0],
            "waypoints": [[0.4, 0.3], [0.8, -0.2]], "waypoint_velocities": [null, [0.5, -0.2]], "options": {"sweeps": 2}});
        if third {
            problem["max_jerk"] = json!([8.0, 8.0]);
        }
        let (code, out, err) = plan(&problem.to_string());
        assert_eq!(code, 0, "{err}");
        assert_eq!(out["order"], json!(if third { 3 } else { 2 }));
        let secs = out["sections"].as_array().unwrap();
        assert_eq!(secs.len(), 3);
        let times = arr(&out["waypoint_times"]);
        let wps = [[0.4, 0.3], [0.8, -0.2]];
        let mut t = 0.0;
        for (k, s) in secs.iter().enumerate() {
            assert!(
                (f(&s["start_time"]) - t).abs() < 1e-12,
                "section {k} starts at {} not {t}",
                s["start_time"]
            );
            t += f(&s["duration"]);
            for j in 0..2 {
                let end = f(&s["joints"][j]["final_position"]);
                let want = if k < 2 { wps[k][j] } else { [1.0, -0.5][j] };
                assert!(
                    (end - want).abs() < 1e-9,
                    "section {k} joint {j} ends at {end}, not {want}"
                );
                if k < 2 {
                    assert!((times[k] - t).abs() < 1e-12);
                    let v_next = if third {
                        secs[k + 1]["joints"][j]["segments"][0][2].clone()
                    } else {
                        secs[k + 1]["joints"][j]["segments"][0]["velocity"].clone()
                    };
                    assert!(
                        (f(&s["joints"][j]["final_velocity"]) - f(&v_next)).abs() < 1e-9,
                        "velocity not chained at waypoint {k}"
                    );
                    if third {
                        let a_next = f(&secs[k + 1]["joints"][j]["segments"][0][3]);
                        assert!(
                            (f(&s["joints"][j]["final_acceleration"]) - a_next).abs() < 1e-9
                                && (a_next - f(&out["waypoint_accelerations"][k][j])).abs() < 1e-12
                        );
                    }
                }
            }
        }
        assert!((f(&out["duration"]) - t).abs() < 1e-12);
        // the fixed velocity is kept
        assert_eq!(out["waypoint_velocities"][1], json!([0.5, -0.2]));
    }
    let base = json!({"position": [0.0], "target_position": [1.0], "max_velocity": [1.0], "max_acceleration": [1.0], "waypoints": [[0.5]]});
    for (options, field) in [
        (
            json!({"synchronization": "paper"}),
            "options.synchronization",
        ),
        (
            json!({"reject_illogical": true}),
            "options.reject_illogical",
        ),
    ] {
        let mut p = base.clone();
        p["options"] = options;
        let (code, _, err) = plan(&p.to_string());
        assert_eq!(
            (code, err["error"]["field"].clone()),
            (2, json!(field)),
            "{err}"
        );
    }
    let mut p = base.clone();
    p.as_object_mut().unwrap().remove("waypoints");
    p["options"] = json!({"sweeps": 3});
    let (code, _, err) = plan(&p.to_string());
    assert_eq!(
        (code, err["error"]["field"].clone()),
        (2, json!("options.sweeps")),
        "{err}"
    );
}

/// Two joints from a moving, accelerating start to a moving target with a target acceleration,
/// per-direction limits and exact synchronisation: the rows start from the given acceleration
/// and integrate to the target state. Catches `acceleration` / `target_acceleration` /
/// `min_velocity` read but not passed to the third-order problem, the joints' arrays
/// crossed, or the options' synchronisation dropped (joints relaxed under the paper's policy).
#[test]
fn third_order_from_an_accelerating_start() {
    let problem = json!({
        "position": [0.0, 1.0], "velocity": [0.3, -0.2], "acceleration": [0.5, -0.4],
        "target_position": [1.0, 0.2], "target_velocity": [0.1, 0.0], "target_acceleration": [0.0, 0.2],
        "max_velocity": [1.0, 0.8], "max_acceleration": [2.0, 1.5], "max_jerk": [5.0, 3.0],
        "min_velocity": [-1.0, -0.6],
        "options": {"synchronization": "exact", "shape": "spread", "daring_fraction": 0.8, "forbid_overspeed": false}
    });
    let (code, out, err) = plan(&problem.to_string());
    assert_eq!(code, 0, "{err}");
    check_jerk_plan(&problem, &out);
    for (i, a0) in [0.5, -0.4].into_iter().enumerate() {
        assert_eq!(f(&out["joints"][i]["segments"][0][3]), a0, "joint {i}");
        assert_eq!(out["joints"][i]["relaxed"], false);
        assert!(f(&out["joints"][i]["final_acceleration"]) == [0.0, 0.2][i]);
    }
    // joint 1 moves backward: its lower velocity limit, −0.6, holds
    let mut v = -0.2_f64;
    let rows = out["joints"][1]["segments"].as_array().unwrap();
    for (k, r) in rows.iter().enumerate() {
        let r = arr(r);
        let next = rows.get(k + 1).map_or(f(&out["duration"]), |n| f(&n[0]));
        let d = next - r[0];
        // the extreme inside a piece: where the acceleration crosses zero
        let tz = if r[4] != 0.0 { -r[3] / r[4] } else { -1.0 };
        if tz > 0.0 && tz < d {
            v = v.min(r[2] + r[3] * tz + r[4] * tz * tz / 2.0);
        }
        v = v.min(r[2] + r[3] * d + r[4] * d * d / 2.0);
    }
    assert!(v >= -0.6 * (1.0 + 1e-9), "{v}");
}

/// Without `max_jerk` an acceleration is not part of the problem: a nonzero `acceleration` or
/// `target_acceleration` is refused naming the field and the joint (exit 2), not dropped;
/// zeros are accepted. Catches the acceleration silently ignored by the second-order planner,
/// the refusal naming the wrong joint (hardcoded 0), and zeros refused.
#[test]
fn an_acceleration_without_max_jerk_is_refused() {
    let two = json!({"position": [0.0, 0.0], "target_position": [0.5, 0.5], "max_velocity": [1.0, 1.0], "max_acceleration": [1.0, 1.0]});
    for field in ["acceleration", "target_acceleration"] {
        let mut p = two.clone();
        p[field] = json!([0.0, 0.25]);
        let (code, e) = refusal(&p);
        assert_eq!(code, 2, "{e}");
        assert_eq!(
            (
                e["source"].as_str(),
                e["kind"].as_str(),
                e["field"].as_str()
            ),
            (Some("input"), Some("invalid_value"), Some(field)),
            "{e}"
        );
        assert_eq!(e["joint"], 1, "{e}");
        assert!(
            e["message"].as_str().unwrap().contains(field)
                && e["message"].as_str().unwrap().contains("max_jerk"),
            "{e}"
        );
        p[field] = json!([0.0, 0.0]);
        let (code, out, err) = plan(&p.to_string());
        assert_eq!((code, out["order"].clone()), (0, json!(2)), "{err}");
        // a wrong length is a length refusal naming the field
        p[field] = json!([0.0]);
        let (code, e) = refusal(&p);
        assert_eq!(
            (code, e["kind"].as_str(), e["field"].as_str()),
            (2, Some("length"), Some(field)),
            "{e}"
        );
    }
}

/// A jerk limit of zero or below is the planner's refusal (exit 1, `non_positive_limit`,
/// quantity `max_jerk`) naming the joint; a `max_jerk` of the wrong length is an input refusal
/// naming it; a misspelt key is still refused. Catches `max_jerk` not checked (a plan with
/// jerk 0, or a panic), the joint lost on the way to the JSON, lengths not checked for the new
/// fields, and `deny_unknown_fields` dropped.
#[test]
fn a_jerk_limit_not_positive_is_refused_naming_the_joint() {
    let two = json!({"position": [0.0, 0.0], "target_position": [0.5, 0.5], "max_velocity": [1.0, 1.0], "max_acceleration": [1.0, 1.0]});
    for (jerk, joint) in [(json!([1.0, 0.0]), 1), (json!([-2.0, 1.0]), 0)] {
        let mut p = two.clone();
        p["max_jerk"] = jerk.clone();
        let (code, e) = refusal(&p);
        assert_eq!(code, 1, "{jerk}: {e}");
        assert_eq!(
            (
                e["source"].as_str(),
                e["variant"].as_str(),
                e["quantity"].as_str()
            ),
            (
                Some("planner"),
                Some("non_positive_limit"),
                Some("max_jerk")
            ),
            "{e}"
        );
        assert_eq!(e["joint"], joint, "{e}");
        assert_eq!(f(&e["value"]), jerk[joint].as_f64().unwrap());
    }
    let mut p = two.clone();
    p["max_jerk"] = json!([1.0, 1.0, 1.0]);
    let (code, e) = refusal(&p);
    assert_eq!(
        (code, e["kind"].as_str(), e["field"].as_str()),
        (2, Some("length"), Some("max_jerk")),
        "{e}"
    );
    p["max_jerk"] = json!([1.0, 1.0]);
    p["acceleration"] = json!([0.0]);
    let (code, e) = refusal(&p);
    assert_eq!(
        (code, e["kind"].as_str(), e["field"].as_str()),
        (2, Some("length"), Some("acceleration")),
        "{e}"
    );
    let mut p = two.clone();
    p["max_jerks"] = json!([1.0, 1.0]);
    let (code, e) = refusal(&p);
    assert_eq!(
        (code, e["kind"].as_str()),
        (2, Some("invalid_problem")),
        "{e}"
    );
}

/// With `max_jerk`, the second-order options that mean nothing in third order are refused
/// naming the option (exit 2, `unsupported_option`), not ignored; their default values are
/// accepted. Catches a trapezoid shape, a daring fraction or the overspeed rule silently
/// dropped by the third-order planner, and the refusal naming the wrong option.
#[test]
fn second_order_options_with_max_jerk_are_refused() {
    let base = json!({"position": [0.0], "target_position": [0.5], "max_velocity": [1.0], "max_acceleration": [1.0], "max_jerk": [4.0]});
    for (option, value) in [
        ("shape", json!("trapezoid")),
        ("daring_fraction", json!(0.5)),
        ("forbid_overspeed", json!(true)),
    ] {
        let mut p = base.clone();
        p["options"] = json!({ option: value });
        let (code, e) = refusal(&p);
        assert_eq!(code, 2, "{option}: {e}");
        assert_eq!(
            (e["source"].as_str(), e["kind"].as_str()),
            (Some("input"), Some("unsupported_option")),
            "{e}"
        );
        assert_eq!(e["field"], format!("options.{option}"), "{e}");
        assert!(e["message"].as_str().unwrap().contains(option), "{e}");
        // without max_jerk the same option is planned
        p.as_object_mut().unwrap().remove("max_jerk");
        let (code, _, err) = plan(&p.to_string());
        assert_eq!(code, 0, "{option} second order: {err}");
    }
    // the options third order does use: synchronisation and reject_illogical
    let mut p = base.clone();
    p["target_velocity"] = json!([-0.2]);
    let (code, e) = refusal(&p);
    assert_eq!((code, e["variant"].as_str()), (1, Some("illogical")), "{e}");
    p["options"] =
        json!({"reject_illogical": false, "synchronization": "exact", "shape": "spread"});
    let (code, out, err) = plan(&p.to_string());
    assert_eq!(code, 0, "{err}");
    check_jerk_plan(&p, &out);
    // a bad shape name is still the name's refusal
    p["options"] = json!({"shape": "round"});
    let (code, e) = refusal(&p);
    assert_eq!(
        (code, e["kind"].as_str()),
        (2, Some("invalid_value")),
        "{e}"
    );
}
