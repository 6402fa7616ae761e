#!/usr/bin/env bash
# The Python tests: builds the `srmr` package into a virtual environment
# (target/python-venv, made if missing, with maturin, numpy, gymnasium,
# pettingzoo, pytest and pillow from the package index) and runs pytest.
# `cargo test` runs this (tests/cli/python.rs), with SRMR_BIN set to the binary.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="${SRMR_VENV:-$root/target/python-venv}"
python="${SRMR_PYTHON:-python3}"
pip() { "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$@"; }
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import maturin" 2>/dev/null; then
    pip "maturin>=1.5,<2"
fi
# The other packages install while the extension compiles (the one waits
# on the network and the disk, the other on the processor).
installing=
if ! "$venv/bin/python" -c "import numpy, gymnasium, pettingzoo, pytest, PIL" 2>/dev/null; then
    pip "numpy>=1.24" "gymnasium>=1.0" "pettingzoo>=1.27" "pytest>=7" "pillow>=9" &
    installing=$!
fi
# The `pytest` profile (crates/py/Cargo.toml): optimised, quick to compile.
wheels="$root/target/python/wheels"
rm -rf "$wheels"
(cd "$root" && CARGO_TARGET_DIR="$root/target/python" \
    "$venv/bin/maturin" build --profile pytest --quiet --compatibility linux --out "$wheels")
if [ -n "$installing" ]; then
    wait "$installing"
fi
pip --no-deps --force-reinstall "$wheels"/*.whl
cd "$root"
exec "$venv/bin/python" -m pytest python/tests -q "$@"
