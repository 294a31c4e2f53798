//! `armctl run`: the shipped scenarios run and report; every kind of mistake in a scenario is
//! refused before anything runs, naming the file, the line, the key and the reason.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn armctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_armctl"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh folder of its own: tests run in parallel, and two of them run the same example
/// (`the_other_scenarios_run` and `the_water_is_felt` both run water_crossing), so the name
/// carries a counter as well as the process.
fn tmp(name: &str) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("armctl-scenario-{}-{k}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BASE: &str = r#"name = "base"
[arm]
model = "vicarm"
start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]

[payload]
mass = 1.0

[plant]
seed = 2

[plant.sensors]
velocity_noise = 0.2

[controller.supervisor]
ease = 0.2

[run]
max_duration = 1.0

[[moves]]
target = [0.1, 0.4, -0.3, 0.0, 0.0, 0.0]
"#;

/// `BASE` with line `line` (from 1) replaced by `with`.
fn with_line(line: usize, with: &str) -> String {
    let mut lines: Vec<&str> = BASE.lines().collect();
    lines[line - 1] = with;
    lines.join("\n") + "\n"
}

/// Runs `text` as a scenario; expects a refusal and returns (kind, line, key, reason), checking
/// that nothing was written.
fn refused(name: &str, text: &str) -> (String, usize, String, String) {
    let dir = tmp(name);
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let r = armctl()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr).to_string();
    assert_eq!(r.status.code(), Some(2), "{name}: {stderr}");
    assert!(
        !out.exists(),
        "{name}: the run wrote {} before refusing",
        out.display()
    );
    let prefix = format!("armctl: scenario refused: {}:", file.display());
    let rest = stderr
        .trim()
        .strip_prefix(&prefix)
        .unwrap_or_else(|| panic!("{name}: {stderr}"));
    let mut parts = rest.splitn(5, ": ");
    let pos = parts.next().unwrap();
    let line: usize = pos.split(':').next().unwrap().parse().unwrap();
    let kind = parts.next().unwrap().to_string();
    let key = parts.next().unwrap().to_string();
    let reason = parts.collect::<Vec<_>>().join(": ");
    let _ = std::fs::remove_dir_all(&dir);
    (kind, line, key, reason)
}

#[test]
fn the_base_scenario_is_accepted() {
    let dir = tmp("base");
    let file = dir.join("s.toml");
    std::fs::write(&file, BASE).unwrap();
    let r = armctl()
        .arg("run")
        .arg(&file)
        .arg("--check")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A misspelt key (catches a table without deny_unknown_fields, and an error that does not
/// say where).
#[test]
fn an_unknown_key_is_refused() {
    let (kind, line, key, reason) = refused("unknown", &with_line(10, "sede = 2"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("unknown key", 10, "plant.sede"),
        "{reason}"
    );
    assert!(
        reason.contains("unknown field `sede`") && reason.contains("seed"),
        "{reason}"
    );
    // in an array of tables too
    let (kind, line, key, _) = refused("unknown2", &(BASE.to_string() + "speed = 3\n"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("unknown key", 23, "moves[0].speed")
    );
}

/// A string where a number goes, a scalar where an array goes (catches an error that names no
/// key).
#[test]
fn a_wrong_type_is_refused() {
    let (kind, line, key, reason) = refused("type", &with_line(13, "velocity_noise = \"high\""));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("wrong type", 13, "plant.sensors.velocity_noise"),
        "{reason}"
    );
    assert!(reason.contains("invalid type"), "{reason}");
    let (kind, line, key, _) = refused("type2", &with_line(22, "target = 0.1"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("wrong type", 22, "moves[0].target")
    );
    // a joint vector of the wrong length is a wrong type too, and says how long it must be
    let (kind, line, key, reason) = refused("type3", &with_line(22, "target = [0.1, 0.4, -0.3]"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("wrong type", 22, "moves[0].target")
    );
    assert!(reason.contains("6 joints"), "{reason}");
}

/// A missing arm, a missing move list (catches defaults that hide a forgotten table).
#[test]
fn a_missing_key_is_refused() {
    let (kind, _, key, reason) = refused("missing", &with_line(3, ""));
    assert_eq!(
        (kind.as_str(), key.as_str()),
        ("missing key", "arm.model"),
        "{reason}"
    );
    let text: String = BASE.lines().take(20).collect::<Vec<_>>().join("\n") + "\n";
    let (kind, _, key, _) = refused("missing2", &text);
    assert_eq!((kind.as_str(), key.as_str()), ("missing key", "moves"));
}

/// Values out of range, with the core's reasons (catches a scenario layer that passes values
/// through unchecked, or reports the default's line instead of the key's).
#[test]
fn an_out_of_range_value_is_refused() {
    let (kind, line, key, reason) = refused("range", &with_line(16, "ease = 1.5"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 16, "controller.supervisor.ease"),
        "{reason}"
    );
    assert!(
        reason.contains("1.5") && reason.contains("(0, 1)"),
        "{reason}"
    );
    let (kind, line, key, reason) = refused("range2", &with_line(13, "velocity_noise = -0.2"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 13, "plant.sensors.velocity_noise"),
        "{reason}"
    );
    let (kind, line, key, reason) = refused("range3", &with_line(7, "mass = -1.0"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 7, "payload.mass"),
        "{reason}"
    );
    let (kind, line, key, _) = refused("range4", &with_line(19, "max_duration = 0.0"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 19, "run.max_duration")
    );
    let (kind, line, key, reason) = refused(
        "range5",
        &with_line(4, "start = [0.0, 0.3, 2.0, 0.0, 0.0, 0.0]"),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 4, "arm.start[2]"),
        "{reason}"
    );
    let (kind, line, key, reason) = refused("range6", &with_line(3, "model = \"r2d2\""));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 3, "arm.model"),
        "{reason}"
    );
    let (kind, line, key, _) = refused(
        "choice",
        &(with_line(12, "[plant.sensors]\nside = \"elbow\"")),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 13, "plant.sensors.side")
    );
}

/// The end stops' keys are read into the plant and checked by it at their own line: a stop too
/// stiff for the VIC-ARM's sub-step (400 Hz at dt/5), a negative damping ratio (catches keys
/// missing from the `[plant]` table, values not passed on, and a refusal reported at
/// `plant` rather than the key).
#[test]
fn the_end_stop_keys_are_read_and_checked() {
    let text = with_line(
        10,
        "seed = 2\nend_stops = false\nend_stop_frequency = 30.0\nend_stop_damping_ratio = 0.5",
    );
    let s = armctl_cli::scenario::Scenario::parse(&text, Path::new("s.toml")).unwrap();
    let cfg = *s.plant().unwrap().config();
    assert_eq!(
        (
            cfg.end_stops,
            cfg.end_stop_frequency,
            cfg.end_stop_damping_ratio
        ),
        (false, 30.0, 0.5)
    );
    let cfg = *armctl_cli::scenario::Scenario::parse(BASE, Path::new("s.toml"))
        .unwrap()
        .plant()
        .unwrap()
        .config();
    assert_eq!(
        (
            cfg.end_stops,
            cfg.end_stop_frequency,
            cfg.end_stop_damping_ratio
        ),
        (true, 50.0, 1.0),
        "the defaults"
    );
    let (kind, line, key, reason) = refused(
        "stop",
        &with_line(10, "seed = 2\nend_stop_frequency = 400.0"),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 11, "plant.end_stop_frequency"),
        "{reason}"
    );
    assert!(
        reason.contains("would not be stable at this sub-step"),
        "{reason}"
    );
    let (kind, line, key, reason) = refused(
        "stop2",
        &with_line(10, "seed = 2\nend_stop_damping_ratio = -1.0"),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 11, "plant.end_stop_damping_ratio"),
        "{reason}"
    );
}

/// `controller.max_jerk` is read into the controller (its plans third order, with these limits)
/// and checked by it at its own line and joint (catches the key dropped, or refused as the
/// controller's without naming it).
#[test]
fn the_jerk_key_is_read_and_checked() {
    let text = with_line(
        15,
        "[controller]\nmax_jerk = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]\n[controller.supervisor]",
    );
    let s = armctl_cli::scenario::Scenario::parse(&text, Path::new("s.toml")).unwrap();
    let c = s.controller().unwrap();
    assert!(c.third_order());
    assert_eq!(c.max_jerk(), &[10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
    assert!(
        !armctl_cli::scenario::Scenario::parse(BASE, Path::new("s.toml"))
            .unwrap()
            .controller()
            .unwrap()
            .third_order(),
        "second order without a jerk or rate limit"
    );
    let (kind, line, key, reason) = refused(
        "jerk",
        &with_line(
            15,
            "[controller]\nmax_jerk = [10.0, 20.0, 0.0, 40.0, 50.0, 60.0]\n[controller.supervisor]",
        ),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("invalid value", 16, "controller.max_jerk[2]"),
        "{reason}"
    );
    assert!(reason.contains("[1e-8, 1e8]"), "{reason}");
}

/// Moves the planner refuses, found before the run (catches a check that only runs when the
/// move is reached, and one that names no joint).
#[test]
fn an_illegal_move_is_refused() {
    // joint 1 of the VIC-ARM reaches at most 3.316 rad
    let (kind, line, key, reason) = refused(
        "move",
        &with_line(22, "target = [0.1, 3.5, -0.3, 0.0, 0.0, 0.0]"),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("illegal move", 22, "moves[0].target[1]"),
        "{reason}"
    );
    assert!(
        reason.contains("out_of_reach") && reason.contains("joint 1"),
        "{reason}"
    );
    // a final velocity against the displacement: illogical
    let (kind, line, key, reason) = refused(
        "move2",
        &(BASE.to_string() + "velocity = [-0.1, 0.0, 0.0, 0.0, 0.0, 0.0]\n"),
    );
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("illegal move", 23, "moves[0].velocity[0]"),
        "{reason}"
    );
    assert!(reason.contains("illogical"), "{reason}");
    // the second of two chained moves, planned from the first one's end
    let text = BASE.to_string() + "\n[[moves]]\ntarget = [0.1, 0.4, -0.3, 0.0, 0.0, 0.0]\nvelocity = [0.0, 0.0, 0.1, 0.0, 0.0, 0.0]\n";
    let (kind, line, key, reason) = refused("move3", &text);
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("illegal move", 26, "moves[1].velocity[2]"),
        "{reason}"
    );
    // a pose out of reach
    let text = with_line(
        22,
        "pose = { position = [3.0, 0.0, 0.5], rpy = [0.0, 0.0, 0.0] }",
    );
    let (kind, line, key, _) = refused("move4", &text);
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("illegal move", 22, "moves[0].pose")
    );
}

/// An arm from a URDF file beside the scenario (or at an absolute path); one that is not there
/// is refused as unreadable (catches a path taken relative to the working folder).
#[test]
fn an_arm_from_urdf() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../armctl/tests/data/arm6.urdf");
    let dir = tmp("urdf");
    std::fs::copy(&urdf, dir.join("arm6.urdf")).unwrap();
    let text = BASE
        .replace("model = \"vicarm\"", "urdf = \"arm6.urdf\"")
        .replace(
            "start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]",
            "start = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
        )
        .replace(
            "target = [0.1, 0.4, -0.3, 0.0, 0.0, 0.0]",
            "target = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]",
        );
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    let elsewhere = std::env::temp_dir();
    let r = armctl()
        .current_dir(&elsewhere)
        .arg("run")
        .arg(dir.join("s.toml"))
        .arg("--check")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("(6 joints)"));
    let (kind, line, key, _) = refused("urdf-missing", &text.replace("arm6.urdf", "no_such.urdf"));
    assert_eq!(
        (kind.as_str(), line, key.as_str()),
        ("cannot read", 3, "arm.urdf")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Not TOML at all.
#[test]
fn a_syntax_error_is_refused() {
    let dir = tmp("syntax");
    let file = dir.join("s.toml");
    std::fs::write(&file, with_line(10, "seed = = 2")).unwrap();
    let r = armctl().arg("run").arg(&file).output().unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr.contains(&format!("{}:10:", file.display())) && stderr.contains("not TOML"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn run_example(name: &str) -> (Output, PathBuf) {
    let out = tmp(&format!("example-{name}"));
    let r = armctl()
        .current_dir(repo())
        .args(["run", &format!("examples/scenarios/{name}.toml"), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "{name}: {}\n{}",
        String::from_utf8_lossy(&r.stderr),
        String::from_utf8_lossy(&r.stdout)
    );
    (r, out)
}

fn ticks_logged(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("ticks.csv"))
        .unwrap()
        .lines()
        .count()
        - 1
}

/// The paper's case: an alarm on a shoulder or elbow joint with its slope, a replan, the hover
/// at 20 ms, every joint arriving, and the log holding every tick the report counts.
#[test]
fn the_paper_scenario_runs_and_reports() {
    let (r, out) = run_example("paper");
    let s = String::from_utf8_lossy(&r.stdout);
    assert!(s.contains("started at") && s.contains("time-to-go"), "{s}");
    assert!(
        s.lines()
            .any(|l| l.contains("alarm at") && l.contains("estimated slope")),
        "{s}"
    );
    assert!(
        s.contains("replan at") && s.contains("hover for 20 ms"),
        "{s}"
    );
    for j in 0..6 {
        assert!(s.contains(&format!("joint {j} arrived at")), "{s}");
    }
    let ticks: usize = s
        .split("s of plant time (")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(ticks_logged(&out), ticks);
    let mcap = std::fs::metadata(out.join("run.mcap")).unwrap().len();
    assert!(mcap > 100_000, "{mcap} bytes");
    // the figures: the overview, and the velocity and cumulative error of the joints whose plan
    // moves (0–2, and the wrist's 4, which sags under the payload and is replanned back), none
    // of those held still, 3 and 5 (catches figures for every joint, or none)
    let png = |stem: &str| {
        std::fs::metadata(out.join(format!("{stem}.png")))
            .map(|m| m.len())
            .unwrap_or(0)
    };
    assert!(png("overview") > 10_000);
    for j in 0..3 {
        assert!(
            png(&format!("velocity_joint{j}")) > 10_000
                && png(&format!("cumulative_error_joint{j}")) > 10_000,
            "joint {j}"
        );
    }
    assert_eq!(png("velocity_joint3") + png("velocity_joint5"), 0);
    let pngs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert!(
        s.contains(&format!("figures: {pngs} (PNG and SVG)")),
        "{pngs}: {s}"
    );
    let _ = std::fs::remove_dir_all(&out);
    // --no-figures: the log, no figure
    let bare = tmp("no-figures");
    let r = armctl()
        .current_dir(repo())
        .args([
            "run",
            "examples/scenarios/paper.toml",
            "--no-figures",
            "--out",
        ])
        .arg(&bare)
        .output()
        .unwrap();
    assert!(r.status.success());
    assert!(bare.join("ticks.csv").exists() && !bare.join("overview.png").exists());
    let _ = std::fs::remove_dir_all(&bare);
}

/// The other shipped scenarios run to their end: the payload change and drop happen, the
/// pick and place arrives for every move (catches a plant change never applied, and a pose
/// move the check accepted but the run refused).
#[test]
fn the_other_scenarios_run() {
    let (r, out) = run_example("payload_drop");
    let s = String::from_utf8_lossy(&r.stdout);
    assert!(
        s.contains("at 0.600 s: payload dropped") && s.contains("joint 1 arrived"),
        "{s}"
    );
    let _ = std::fs::remove_dir_all(&out);
    let (r, out) = run_example("pick_and_place");
    let s = String::from_utf8_lossy(&r.stdout);
    for m in [
        "above the part",
        "down to the part",
        "lift, heading for the place",
        "above the place",
        "down to the place",
        "home",
    ] {
        assert!(s.contains(&format!("{m} started at")), "{m}: {s}");
    }
    assert_eq!(s.matches("joint 0 arrived").count(), 6, "{s}");
    assert!(!s.contains("FAULT"), "{s}");
    let _ = std::fs::remove_dir_all(&out);
    let (r, out) = run_example("water_crossing");
    let s = String::from_utf8_lossy(&r.stdout);
    assert!(
        s.contains("alarm at") && s.contains("joint 0 arrived") && !s.contains("FAULT"),
        "{s}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// The water slows the crossing: the same swing without the tank ends sooner and raises no
/// alarm (catches a medium that is parsed but never given to the plant).
#[test]
fn the_water_is_felt() {
    let src =
        std::fs::read_to_string(repo().join("examples/scenarios/water_crossing.toml")).unwrap();
    let dry: String = {
        let start = src.find("[medium]").unwrap();
        let end = src.find("[plant]").unwrap();
        format!("{}{}", &src[..start], &src[end..])
    };
    let dir = tmp("dry");
    std::fs::write(dir.join("dry.toml"), dry).unwrap();
    let r = armctl()
        .arg("run")
        .arg(dir.join("dry.toml"))
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(r.status.success());
    let dry_out = String::from_utf8_lossy(&r.stdout).to_string();
    let (r, out) = run_example("water_crossing");
    let wet_out = String::from_utf8_lossy(&r.stdout).to_string();
    let arrival = |s: &str| -> f64 {
        s.split("joint 0 arrived at ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(!dry_out.contains("alarm at"), "{dry_out}");
    assert!(
        arrival(&wet_out) > arrival(&dry_out) + 0.05,
        "wet {} dry {}",
        arrival(&wet_out),
        arrival(&dry_out)
    );
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scenario run twice with the same seed gives byte-identical logs, on one core or on many:
/// once pinned to one CPU (`taskset -c 0`: the loop and the log's writer thread share it),
/// once free on every CPU while a second run competes with it. Catches a log whose bytes
/// depend on when the writer thread runs (a flush by wall-clock time, a record reordered), a
/// noise generator seeded from the clock, and anything else in the run that is not a pure
/// function of the scenario.
#[test]
fn the_same_seed_gives_byte_identical_logs_on_one_core_and_on_many() {
    let run = |dir: &Path, pinned: bool| {
        let mut c = if pinned {
            let mut c = Command::new("taskset");
            c.args(["-c", "0", env!("CARGO_BIN_EXE_armctl")]);
            c
        } else {
            armctl()
        };
        c.current_dir(repo())
            .args([
                "run",
                "examples/scenarios/payload_drop.toml",
                "--no-figures",
                "--out",
            ])
            .arg(dir);
        c
    };
    let one = tmp("one-core");
    let r = run(&one, true)
        .output()
        .expect("taskset (util-linux) runs the pinned run");
    assert!(
        r.status.success(),
        "pinned: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let many = tmp("many-cores");
    let rival = tmp("rival");
    let mut other = run(&rival, false).spawn().unwrap();
    let r = run(&many, false).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(other.wait().unwrap().success());
    for file in ["ticks.csv", "events.csv", "run.mcap"] {
        let a = std::fs::read(one.join(file)).unwrap();
        let b = std::fs::read(many.join(file)).unwrap();
        let c = std::fs::read(rival.join(file)).unwrap();
        assert!(a.len() > 1000, "{file}: {} bytes", a.len());
        assert!(
            a == b && b == c,
            "{file}: the runs differ ({} / {} / {} bytes)",
            a.len(),
            b.len(),
            c.len()
        );
    }
    for d in [one, many, rival] {
        let _ = std::fs::remove_dir_all(d);
    }
}
