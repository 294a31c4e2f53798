//! `armctl sweep`: its rows do not depend on how many threads ran them, and bad grids are
//! refused with a message naming the option.

use std::process::Command;

fn sweep(threads: &str, csv: &std::path::Path) -> String {
    let run = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .args([
            "sweep",
            "--quiet",
            "--sets",
            "1,2",
            "--payloads",
            "0,2.5",
            "--media",
            "air,water",
            "--contenders",
            "b,e",
            "--threads",
            threads,
            "--csv",
        ])
        .arg(csv)
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    String::from_utf8_lossy(&run.stdout).into_owned()
}

/// One thread and two give the same CSV, byte for byte (catches a seed taken from a shared
/// counter or from the order the points finish in).
#[test]
fn rows_do_not_depend_on_the_threads() {
    let dir = std::env::temp_dir().join(format!("armctl-sweep-{}", std::process::id()));
    let (one, two) = (dir.join("one.csv"), dir.join("two.csv"));
    let out = sweep("1", &one);
    sweep("2", &two);
    let (a, b) = (std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    assert_eq!(a, b);
    // 2 sets × 2 payloads × 2 media × 2 controllers, plus the header
    assert_eq!(String::from_utf8(a).unwrap().lines().count(), 1 + 16);
    assert!(
        out.contains("e adaptive") && out.contains("b PID on the fixed plan"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_grids_are_refused() {
    for (flag, value, needle) in [
        ("--contenders", "x", "unknown controller"),
        ("--media", "oil", "unknown medium"),
        ("--payloads=-1", "", "non-negative"),
        ("--noise", "lots", "not a number"),
    ] {
        let args: Vec<&str> = if value.is_empty() {
            vec!["sweep", "--quiet", flag]
        } else {
            vec!["sweep", "--quiet", flag, value]
        };
        let run = Command::new(env!("CARGO_BIN_EXE_armctl"))
            .args(args)
            .output()
            .expect("runs");
        assert!(!run.status.success());
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(needle), "{flag} {value}: {err}");
    }
}
