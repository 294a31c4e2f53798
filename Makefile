# armctl — the two commands a new user needs:
#   make demo   reproduce the paper's experiment and write its figures to out/
#   make test   every test: Rust (cargo) and Python (pytest, in .venv with the package built from source)

PYTHON ?= python3
VENV   ?= .venv
VPY    := $(VENV)/bin/python
PY_TEST_DEPS := pytest numpy ruckig==0.19.4 pin==4.1.0 mujoco==4.0.1

.PHONY: demo test test-rust test-python venv bench clean

demo:
	cargo run --release -- demo

test: test-rust test-python

test-rust:
	cargo test --workspace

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

clean:
	cargo clean
	rm -rf $(VENV) out
