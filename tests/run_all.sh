#!/usr/bin/env bash
# Every test of granet, Rust and Python, from a fresh clone: the README's test command and what
# .ci/run calls. Installs what it needs (crates through cargo, Python packages into .venv).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --check
cargo clippy --all-targets --all-features -- -D warnings
cargo test --all-features

python3 -m venv .venv
. .venv/bin/activate
python -m pip install --quiet --upgrade pip
python -m pip install --quiet pytest hypothesis matplotlib networkx mypy numpy
python -m pip install --quiet .
python -m pytest -q tests/python
python -m mypy.stubtest granet._core
