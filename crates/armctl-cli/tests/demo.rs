//! The demo runs end to end and writes every figure it announces, as PNG and SVG; the planning
//! walk-through (`--plan-only`) too.

use std::process::Command;

fn temp(name: &str) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(format!("armctl-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    out
}

fn assert_figures(out: &std::path::Path, stems: &[&str]) {
    for stem in stems {
        for ext in ["png", "svg"] {
            let path = out.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} missing or empty", path.display());
        }
    }
}

/// The paper's experiment: the report names the alarm, the hover, the replan and every joint's
/// arrival, the twelve figures of Appendix A and the overview are written, and so is the run's
/// log.
#[test]
fn demo_runs_the_experiment_and_writes_its_figures() {
    let out = temp("demo");
    let run = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .args(["demo", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "demo failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    for needle in [
        "step one",
        "alarm at",
        "hover 20 ms",
        "time-to-go",
        "joint 0: home at",
        "joint 1: home at",
        "joint 2: home at",
        "all joints within 1 mrad",
    ] {
        assert!(stdout.contains(needle), "{needle}: {stdout}");
    }
    assert_figures(
        &out,
        &[
            "fig01_velocity_joint0",
            "fig02_velocity_joint1",
            "fig03_cumulative_error_joint0",
            "fig04_cumulative_error_joint1",
            "fig05_minimum_time_joint0",
            "fig06_minimum_time_joint1",
            "fig07_initial_trajectory_joint0",
            "fig08_initial_trajectory_joint1",
            "fig09_replanned_minimum_time_joint0",
            "fig10_replanned_minimum_time_joint1",
            "fig11_current_trajectory_joint0",
            "fig12_current_trajectory_joint1",
            "overview",
        ],
    );
    // the run's log beside the figures is the shipped scenario's: `armctl run` of the file the
    // demo builds in logs the same ticks and events, byte for byte (catches a demo whose built-in
    // experiment drifts from the file users run and edit, or a demo that logs nothing)
    let again = temp("demo-run");
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = manifest.join("../../examples/scenarios/paper.toml");
    let rerun = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&again)
        .output()
        .expect("runs");
    assert!(
        rerun.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    for file in ["ticks.csv", "events.csv"] {
        let a = std::fs::read(out.join(file)).unwrap();
        let b = std::fs::read(again.join(file)).unwrap();
        assert!(a.len() > 1000, "{file}: {} bytes", a.len());
        assert!(a == b, "{file} differs between the demo and armctl run");
    }
    assert!(std::fs::metadata(out.join("run.mcap")).unwrap().len() > 1000);
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&again);
}

#[test]
fn plan_only_walks_through_the_planning_steps() {
    let out = temp("plan-only");
    let run = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .args(["demo", "--plan-only", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "demo failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("step one"), "{stdout}");
    // The move is built so that joint 2 must give up final velocity under the paper's policy.
    assert!(
        stdout
            .lines()
            .any(|l| l.trim_start().starts_with('2') && l.contains("yes")),
        "{stdout}"
    );
    // As the walk-through's documentation says: the Exact policy keeps the same time-to-go (the
    // slowest joint's time lies past joint 2's blocked interval), it does not lengthen the move.
    let t_go: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split("time-to-go ").nth(1))
        .filter_map(|rest| rest.split(' ').next())
        .collect();
    assert_eq!(t_go, ["0.9342"; 3], "{stdout}");
    assert_figures(
        &out,
        &[
            "step1_minimum_time",
            "step2_synchronised_spread",
            "step2_synchronised_trapezoid",
            "step2_exact",
        ],
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn unknown_command_is_an_error() {
    let run = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .arg("fly")
        .output()
        .expect("runs");
    assert!(!run.status.success());
}
