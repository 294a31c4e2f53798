//! The demo runs end to end and writes every figure it announces, as PNG and SVG.

use std::process::Command;

#[test]
fn demo_writes_its_figures() {
    let out = std::env::temp_dir().join(format!("armctl-demo-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_armctl")).args(["demo", "--out"]).arg(&out).output().expect("runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "demo failed: {}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("step one"), "{stdout}");
    // The move is built so that joint 2 must give up final velocity under the paper's policy.
    assert!(stdout.lines().any(|l| l.trim_start().starts_with('2') && l.contains("yes")), "{stdout}");
    // As the demo's documentation says: the Exact policy keeps the same time-to-go (the slowest
    // joint's time lies past joint 2's blocked interval), it does not lengthen the move.
    let t_go: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split("time-to-go ").nth(1))
        .filter_map(|rest| rest.split(' ').next())
        .collect();
    assert_eq!(t_go, ["0.9342"; 3], "{stdout}");
    for stem in ["step1_minimum_time", "step2_synchronised_spread", "step2_synchronised_trapezoid", "step2_exact"] {
        for ext in ["png", "svg"] {
            let path = out.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} missing or empty", path.display());
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn unknown_command_is_an_error() {
    let run = Command::new(env!("CARGO_BIN_EXE_armctl")).arg("fly").output().expect("runs");
    assert!(!run.status.success());
}
