#!/usr/bin/env bash
# Every test of granet, Rust and Python, and the fixed-seed property campaign, from a fresh
# clone: the README's test command and all that .ci/run calls. Installs what it needs (crates
# through cargo, the wheel's build tools and the test tools into venvs of their own).
set -euo pipefail
cd "$(dirname "$0")/.."

# OVITO's Python module (the viewer files' tests) loads OpenGL, EGL, fontconfig and xkbcommon
# even headless; Debian packages them apart.
ovito_libs=(libgl1 libegl1 libopengl0 libfontconfig1 libxkbcommon0)
if command -v dpkg > /dev/null && ! dpkg -s "${ovito_libs[@]}" > /dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq "${ovito_libs[@]}"
fi

cargo fmt --check
cargo clippy --all-targets --all-features -- -D warnings
cargo test --all-features
# The API docs build without a broken or private link (cargo doc opens on the crate's example).
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --all-features

# The Python tests and stubtest run against the portable wheel, installed into a fresh venv with
# no Rust toolchain on PATH (tests/wheel.sh, docs/install.md): the extension is compiled once.
# The wheel builds in target/x86_64-unknown-linux-gnu, so the release build below does not reuse
# it and starts cold in a fresh clone.
bash tests/wheel.sh

# A fixed-seed property campaign (granet fuzz, docs/FINDINGS.md): 200 scenes that satisfy every
# hypothesis by construction, each solved by the certified route. The campaign itself takes about a
# second on 2 cores (the release build before it starts cold in a fresh clone: the wheel above
# builds elsewhere in target/).
# These 200 scenes are known to satisfy the conclusion, so any conclusion failure, solver/KKT
# failure or scene that does not run is a regression of granet and fails CI; the shrunk
# counterexample is left in target/fuzz-ci for `granet run`. (Findings about the paper come from
# the exploratory campaigns of docs/FINDINGS.md, which report and never fail.)
cargo build --release --features cli
rm -rf target/fuzz-ci
started=$(date +%s)
./target/release/granet fuzz --cases 200 --seed 1 --out target/fuzz-ci --json > target/fuzz-ci.json
echo "fuzz campaign: $(( $(date +%s) - started )) s"
python3 - target/fuzz-ci.json <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
bad = {k: c[k] for k in ("conclusion_failures", "solver_failures", "errors") if c[k]}
held = all(t["failed"] == 0 for t in c["hypotheses"].values())
print(f"fuzz: {c['cases']} cases, seed {c['seed']}, d = {c['d']:.0e} spacings, "
      f"{c['conclusion_failures']} conclusion failures, {c['solver_failures']} solver failures")
if c["cases"] != 200 or bad or not held:
    print("fuzz campaign regressed:", bad or "a hypothesis failed on a regular scene")
    for ce in c["counterexamples"]:
        print("  counterexample:", ce["scene"], ce["failed"])
    sys.exit(1)
PY
