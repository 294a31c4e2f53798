//! The C ABI's fuzz case (`case.rs`) on seeded random inputs: a few thousand in `make test`;
//! `ARMCTL_FUZZ_INPUTS=10000000 cargo test --release -p armctl-capi --test fuzz -- --nocapture`
//! for a long run (`ARMCTL_FUZZ_SEED` picks another stream). Every 16th input runs twice and must
//! give the same hash (the same statuses and torques, bit for bit). A failure prints the input's
//! index and bytes in hex; `ARMCTL_FUZZ_REPLAY=<hex>` runs that input alone.

mod case;

/// SplitMix64: the input stream, the same on every machine.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn random_call_sequences_keep_the_rules() {
    if let Ok(h) = std::env::var("ARMCTL_FUZZ_REPLAY") {
        let bytes: Vec<u8> = (0..h.len() / 2)
            .map(|k| u8::from_str_radix(&h[2 * k..2 * k + 2], 16).unwrap())
            .collect();
        println!("hash {:016x}", case::capi_case(&bytes));
        return;
    }
    let inputs: u64 = std::env::var("ARMCTL_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let seed: u64 = std::env::var("ARMCTL_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1976);
    let mut rng = SplitMix(seed);
    let start = std::time::Instant::now();
    let mut bytes = Vec::with_capacity(1024);
    for k in 0..inputs {
        bytes.clear();
        let len = (rng.next() % 1024) as usize;
        while bytes.len() < len {
            bytes.extend_from_slice(&rng.next().to_le_bytes());
        }
        bytes.truncate(len);
        let run = std::panic::catch_unwind(|| {
            let a = case::capi_case(&bytes);
            if k % 16 == 0 {
                assert_eq!(
                    a,
                    case::capi_case(&bytes),
                    "the same input gave another run"
                );
            }
        });
        if run.is_err() {
            panic!("input {k} of seed {seed} failed; bytes {}", hex(&bytes));
        }
    }
    let reached: Vec<u64> = case::REACHED
        .iter()
        .map(|r| r.load(std::sync::atomic::Ordering::Relaxed))
        .collect();
    println!(
        "{inputs} inputs (seed {seed}) in {:.1} s: {} controllers made, {} ticks accepted, {} moves accepted, {} plans made, {} events polled",
        start.elapsed().as_secs_f64(),
        reached[0],
        reached[1],
        reached[2],
        reached[3],
        reached[4]
    );
    // the inputs reach the calls that matter, or the run proves little
    if inputs >= 3000 {
        assert!(
            reached.iter().all(|&r| r * 1000 >= inputs),
            "too little reached: {reached:?}"
        );
    }
}
