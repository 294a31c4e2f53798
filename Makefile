# armctl — the two commands a new user needs:
#   make demo   reproduce the paper's experiment and write its figures to out/
#   make test   every test: Rust (cargo) and Python (pytest, in .venv with the package built from source)

PYTHON ?= python3
VENV   ?= .venv
VPY    := $(VENV)/bin/python
PY_TEST_DEPS := pytest numpy matplotlib mypy==2.4.1 ruckig==0.19.4 pin==4.1.0 mujoco==4.0.1 mcap==1.6.0 dask==2026.11.0 distributed==2026.11.0 example-robot-data==6.0.0

.PHONY: demo test test-rust test-python venv bench fuzz fuzz-stable clean

demo:
	cargo run --release -- demo

test: test-rust test-python

# The property tests draw their cases from this seed, so that a run is the same run everywhere
# (CI included); `make test-rust PROPTEST_RNG_SEED=$$RANDOM` explores other cases. Fuzzing
# (`make fuzz`) is where new inputs are looked for.
PROPTEST_RNG_SEED ?= 1976
export PROPTEST_RNG_SEED

test-rust:
	cargo test --workspace
	# every bench once, in test mode (criterion runs each benchmark a single time), so a bench
	# that no longer runs fails here rather than in a reader's reproduction
	cargo test --workspace --benches

$(VPY):
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip

venv: $(VPY)
	$(VPY) -m pip install --quiet $(PY_TEST_DEPS)

# Builds the extension from source (maturin, isolated build) and runs the Python tests.
test-python: venv
	$(VPY) -m pip install --quiet ./crates/armctl-py
	cd crates/armctl-py && ../../$(VPY) -m pytest -q tests

bench:
	cargo bench -p armctl

# Coverage-guided fuzzing of what takes input (planner, URDF reader, plant, controller, scenario
# files, `armctl plan`'s JSON); needs the nightly toolchain and `cargo install cargo-fuzz`.
# FUZZ_SECONDS per target. Without nightly: `make fuzz-stable` (the same cases, seeded random
# bytes; FUZZ_INPUTS per target).
FUZZ_SECONDS ?= 60
fuzz:
	cd fuzz && for t in plan plan_jerk waypoints urdf plant controller scenario plan_json capi net_packet; do cargo +nightly fuzz run $$t -- -max_total_time=$(FUZZ_SECONDS) -max_len=512 || exit 1; done

FUZZ_INPUTS ?= 100000
fuzz-stable:
	cargo build --release -p armctl --example fuzz_count
	cargo build --release -p armctl-cli --example fuzz_cli_count
	for t in plan plan_jerk waypoints controller plant; do ./target/release/examples/fuzz_count $$t $(FUZZ_INPUTS) || exit 1; done
	for t in scenario plan_json; do ./target/release/examples/fuzz_cli_count $$t $(FUZZ_INPUTS) || exit 1; done

clean:
	cargo clean
	rm -rf $(VENV) out
