//! `armctl rt`: a scenario in real time, its report on stdout and as JSON. Judged by outcomes
//! that hold on a loaded machine too: a run that missed deadlines may fault, but only for them.

use std::path::Path;
use std::process::Command;

fn armctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_armctl"))
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/scenarios")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn a_scenario_runs_in_real_time_and_reports_its_latency() {
    // catches: a report missing its statistics or counters, the JSON not JSON, a fault other than
    // the missed deadlines' (a loop that feeds the controller a wrong time faults otherwise), the
    // timing CSV short of the ticks run
    let dir = std::env::temp_dir().join(format!("armctl-rt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("rt.json");
    let csv = dir.join("rt.csv");
    let out = armctl()
        .args([
            "rt",
            &scenario("paper.toml"),
            "--duration",
            "2",
            "--cpu",
            "0",
            "--json",
        ])
        .arg(&json)
        .arg("--timings")
        .arg(&csv)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("wake-up latency")
            && stdout.contains("99.9 %")
            && stdout.contains("CPU pinning granted"),
        "{stdout}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let ticks = r["ticks"].as_u64().unwrap();
    assert!(ticks > 500, "{r}");
    for key in ["median_us", "p99_us", "p999_us", "max_us"] {
        assert!(
            r["latency"][key].as_f64().unwrap() >= -1.0
                && r["compute"][key].as_f64().unwrap() > 0.0,
            "{r}"
        );
    }
    let l = &r["latency"];
    assert!(
        l["median_us"].as_f64() <= l["p99_us"].as_f64()
            && l["p99_us"].as_f64() <= l["p999_us"].as_f64()
            && l["p999_us"].as_f64() <= l["max_us"].as_f64(),
        "{r}"
    );
    let faults: Vec<&str> = r["faults"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    if r["missed_deadlines"].as_u64().unwrap() == 0 {
        assert!(faults.is_empty(), "{r}");
        assert_eq!(r["final_state"], "holding", "{r}");
        assert_eq!(r["arrivals"], 6, "{r}");
    } else {
        assert!(faults.iter().all(|f| *f == "missed_ticks"), "{r}");
    }
    assert!(
        out.status.success(),
        "a run that ends, faulted or not, exits 0"
    );
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows as u64, ticks + 1, "a header and one row per tick");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_are_refused_with_a_reason() {
    // catches: a negative duration run anyway, a missing file reported without its path
    let out = armctl()
        .args(["rt", &scenario("paper.toml"), "--duration=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--duration -1"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = armctl()
        .args(["rt", "/nonexistent/scenario.toml"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/scenario.toml"));
    // a priority the system refuses is said so, and the run goes on
    let out = armctl()
        .args([
            "rt",
            &scenario("paper.toml"),
            "--duration",
            "0.05",
            "--priority",
            "500",
        ])
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("SCHED_FIFO refused: priority 500"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}
