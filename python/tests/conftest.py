"""Shared fixtures: the `srmr` binary (from SRMR_BIN, set by the Rust test
that runs this suite; else target/debug or target/release; else the PATH) and a scratch directory."""

import os
import shutil
import subprocess

import pytest


@pytest.fixture(scope="session")
def srmr_bin():
    root = os.path.join(os.path.dirname(__file__), "..", "..", "target")
    built = [os.path.join(root, p, "srmr") for p in ("debug", "release")]
    path = os.environ.get("SRMR_BIN") or next(
        (p for p in built if os.path.exists(p)), None
    ) or shutil.which("srmr")
    if not path:
        pytest.fail("set SRMR_BIN to the srmr binary (cargo build) to compare with the CLI")
    return path


@pytest.fixture
def run_srmr(srmr_bin):
    def run(*args):
        done = subprocess.run([srmr_bin, *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run
