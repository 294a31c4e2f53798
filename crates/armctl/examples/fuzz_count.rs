//! The fuzz targets of the core on stable, without cargo-fuzz: seeded random bytes through the
//! same decoding and checks as `fuzz/fuzz_targets/{plan,plan_jerk,waypoints,controller,plant,urdf}.rs`
//! (`crates/armctl-support/src/fuzz_cases.rs`), counting inputs. Every 64th input is run twice and must
//! give the same bits. A panic stops the run and prints the seed, the input's index and its
//! bytes in hex.
//!
//! Usage: `fuzz_count <plan|plan_jerk|waypoints|controller|plant|urdf> <inputs> [seed] [max_len]`, e.g.
//! `cargo run --release -p armctl --example fuzz_count -- plan 100000000`;
//! `fuzz_count replay <target> <hex>` runs one input (a crash report's bytes) again.

use armctl_support::fuzz_cases;
use armctl_support::fuzz_input;

use std::time::Instant;

fn case_of(target: &str) -> (fn(&[u8]) -> u64, usize) {
    match target {
        "plan" => (fuzz_cases::plan_case, 160),
        "plan_jerk" => (fuzz_cases::plan_jerk_case, 240),
        "waypoints" => (fuzz_cases::waypoints_case, 400),
        "controller" => (fuzz_cases::controller_case, 512),
        "plant" => (fuzz_cases::plant_case, 1200),
        "urdf" => (fuzz_cases::urdf_case, 1024),
        other => {
            eprintln!(
                "unknown target {other}: plan, plan_jerk, waypoints, controller, plant, urdf"
            );
            std::process::exit(2)
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("replay") {
        let (case, _) = case_of(&args[2]);
        let bytes = fuzz_input::from_hex(&args[3]);
        println!("hash {:016x}", case(&bytes));
        return;
    }
    let target = args.get(1).map_or("plan", String::as_str);
    let inputs: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let (case, default_len) = case_of(target);
    let max_len: usize = args
        .get(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_len);
    let start = Instant::now();
    let mut total = 0u64;
    let mut combined = 0u64;
    // in chunks, so that a long run reports as it goes
    let chunk = 1_000_000u64.min(inputs.max(1));
    let mut k = 0u64;
    while k < inputs {
        let m = chunk.min(inputs - k);
        let chunk_seed = seed.wrapping_mul(0x9E37_79B9).wrapping_add(k / chunk);
        let mut i = 0u64;
        total += fuzz_input::drive(target, chunk_seed, m, max_len, |bytes| {
            let h = case(bytes);
            if i.is_multiple_of(64) {
                assert_eq!(case(bytes), h, "the same bytes gave different bits");
            }
            combined = combined.rotate_left(5) ^ h;
            i += 1;
        });
        k += m;
        eprintln!(
            "{target}: {k} inputs, {:.1} s",
            start.elapsed().as_secs_f64()
        );
    }
    let secs = start.elapsed().as_secs_f64();
    let (ok, refused) = fuzz_cases::stats();
    let (moderate, first) = if target == "plan_jerk" {
        fuzz_cases::moderate_jerk_refusals()
    } else {
        fuzz_cases::moderate_refusals()
    };
    if target == "plan_jerk" {
        println!("{target}: {} moderate problems (limits 1e-2 to 1e2, time scales 10 ms to 100 s, target state holdable), {moderate} refused", fuzz_cases::moderate_jerk_seen());
    }
    if moderate > 0 {
        println!("{target}: {moderate} moderate problems refused (legal calls, typed refusals); the first:\n{}", first.unwrap_or_default());
    }
    println!("{target}: {total} inputs (seed {seed}, up to {max_len} bytes) in {secs:.1} s, {:.0} inputs/s, no panic; {ok} accepted, {refused} refused (typed); hash {combined:016x}", total as f64 / secs);
}
