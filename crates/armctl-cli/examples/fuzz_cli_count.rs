//! The fuzz targets of the command line's readers on stable, without cargo-fuzz: seeded random
//! bytes through the same decoding and checks as `fuzz/fuzz_targets/{scenario,plan_json}.rs`
//! (`tests/support/fuzz_cli_cases.rs`), counting inputs. Every 64th input is run twice and must
//! give the same bits. A panic stops the run and prints the seed, the input's index and its
//! bytes in hex.
//!
//! Usage: `fuzz_cli_count <scenario|plan_json> <inputs> [seed] [max_len]`, e.g.
//! `cargo run --release -p armctl-cli --example fuzz_cli_count -- scenario 10000000`;
//! `fuzz_cli_count replay <target> <hex>` runs one input again; `fuzz_cli_count show <target> <hex>`
//! prints the text it makes.

use armctl_support::fuzz_cases;
use armctl_support::fuzz_cli_cases;
use armctl_support::fuzz_input;

use std::time::Instant;

fn case_of(target: &str) -> (fn(&[u8]) -> u64, usize) {
    match target {
        "scenario" => (fuzz_cli_cases::scenario_case, 64),
        "plan_json" => (fuzz_cli_cases::plan_json_case, 256),
        other => {
            eprintln!("unknown target {other}: scenario, plan_json");
            std::process::exit(2)
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("replay") => {
            let (case, _) = case_of(&args[2]);
            println!("hash {:016x}", case(&fuzz_input::from_hex(&args[3])));
            return;
        }
        Some("show") => {
            let bytes = fuzz_input::from_hex(&args[3]);
            let mut b = fuzz_input::Bytes::new(&bytes);
            let text = if args[2] == "scenario" {
                fuzz_cli_cases::scenario_text(&mut b)
            } else {
                fuzz_cli_cases::plan_json_text(&mut b)
            };
            println!("{text}");
            return;
        }
        _ => {}
    }
    let target = args.get(1).map_or("scenario", String::as_str);
    let inputs: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let (case, default_len) = case_of(target);
    let max_len: usize = args
        .get(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_len);
    let start = Instant::now();
    let mut total = 0u64;
    let mut combined = 0u64;
    let chunk = 100_000u64.min(inputs.max(1));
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
    println!("{target}: {total} inputs (seed {seed}, up to {max_len} bytes) in {secs:.1} s, {:.0} inputs/s, no panic; {ok} accepted, {refused} refused (typed); hash {combined:016x}", total as f64 / secs);
}
