#!/usr/bin/env bash
# The Python tests: builds the `srmr` package into a virtual environment
# (target/python-venv, made if missing, with maturin, numpy, gymnasium,
# pettingzoo, pytest and pillow from the package index) and runs pytest.
# `cargo test` runs this (tests/cli/python.rs), with SRMR_BIN set to the binary.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="${SRMR_VENV:-$root/target/python-venv}"
python="${SRMR_PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import maturin, numpy, gymnasium, pettingzoo, pytest, PIL" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
        "maturin>=1.5,<2" "numpy>=1.24" "gymnasium>=1.0" "pettingzoo>=1.27" "pytest>=7" "pillow>=9"
fi
# Release: the examples learn, and the benchmark measures.
(cd "$root" && VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="$root/target/python" \
    "$venv/bin/maturin" develop --release --quiet)
cd "$root"
exec "$venv/bin/python" -m pytest python/tests -q "$@"
