"""What several test files share: the `armctl` command-line binary, for comparing what Python
writes with what the CLI writes."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def find_armctl_binary():
    """The `armctl` binary: $ARMCTL_BIN, else the one cargo builds with the profile `cargo test`
    uses (so after `make test-rust` this is only a check that it is up to date; cargo puts it
    under $CARGO_TARGET_DIR or target/, and says where)."""
    if os.environ.get("ARMCTL_BIN"):
        return os.environ["ARMCTL_BIN"]
    out = subprocess.run(
        ["cargo", "build", "-p", "armctl-cli", "--profile", "test", "--message-format=json"],
        cwd=REPO, capture_output=True, text=True, check=True,
    )
    for line in out.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "armctl" and msg.get("executable"):
            return msg["executable"]
    raise RuntimeError("cargo built no armctl executable:\n" + out.stderr)


@pytest.fixture(scope="session")
def armctl_bin():
    """The path of the `armctl` binary (built once per session)."""
    return find_armctl_binary()
