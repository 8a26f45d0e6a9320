#!/usr/bin/env bash
# Builds the portable wheel of granet and tests it as a user elsewhere would get it
# (docs/install.md).
#
#   bash tests/wheel.sh               build, then test the installed wheel
#   bash tests/wheel.sh --build-only  build only
#
# Build: maturin with zig as the linker, so the extension links against glibc 2.17's symbols
# whatever this machine's glibc is; release profile, into
# target/wheels/granet-*-cp39-abi3-manylinux2014_x86_64.manylinux_2_17_x86_64.whl.
# maturin, ziglang and auditwheel are pinned and live in target/wheel-tools.
# Test: a fresh venv gets the wheel and its `test` extra; pytest and stubtest run on a copy of
# tests/python (and of the examples/ it reads) in a temporary directory, with no cargo or rustc
# on PATH and the source tree not importable, so the tests see the installed package only.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

build_only=false
case "${1:-}" in
    "") ;;
    --build-only) build_only=true ;;
    *) echo "usage: bash tests/wheel.sh [--build-only]" >&2; exit 2 ;;
esac

# The tag the wheel must carry: glibc 2.17 is the oldest that Rust's standard library supports.
tag=manylinux_2_17_x86_64

tools=target/wheel-tools
[ -x "$tools/bin/python" ] || python3 -m venv "$tools"
"$tools/bin/python" -m pip install --quiet --disable-pip-version-check \
    maturin==1.16.0 ziglang==0.17.1 auditwheel==6.8.2

rm -f target/wheels/granet-*.whl
started=$(date +%s)
# maturin finds zig (the ziglang package) through the tools venv's python on PATH.
PATH="$root/$tools/bin:$PATH" maturin build --release --zig --compatibility manylinux2014 \
    --out target/wheels
echo "wheel build: $(( $(date +%s) - started )) s"

wheels=(target/wheels/granet-*.whl)
[ "${#wheels[@]}" -eq 1 ] || { echo "expected one wheel, found: ${wheels[*]}" >&2; exit 1; }
wheel=$root/${wheels[0]}
case "$wheel" in
    *-cp39-abi3-manylinux2014_x86_64.manylinux_2_17_x86_64.whl) ;;
    *) echo "unexpected wheel tag: $wheel" >&2; exit 1 ;;
esac
# auditwheel reads the symbol versions the extension needs and names the tag they allow.
shown=$("$tools/bin/auditwheel" show "$wheel" | tr -s ' \n' ' ')
case "$shown" in
    *"consistent with the following platform tag: \"$tag\""*) ;;
    *) echo "auditwheel does not confirm $tag: $shown" >&2; exit 1 ;;
esac
echo "wheel: $wheel ($tag, confirmed by auditwheel)"
$build_only && exit 0

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# PATH without cargo, rustc or ~/.cargo/bin: nothing below can build the extension from source.
clean=$work/venv/bin
IFS=: read -r -a dirs <<< "$PATH"
for dir in "${dirs[@]}"; do
    case "$dir" in
        "" | "$HOME/.cargo/bin" | "${CARGO_HOME:-$HOME/.cargo}/bin") continue ;;
    esac
    [ -x "$dir/cargo" ] || [ -x "$dir/rustc" ] || clean=$clean:$dir
done

python3 -m venv "$work/venv"
# The tests keep the repository's layout: some read examples/ through ../../examples.
mkdir "$work/tests"
cp -r tests/python "$work/tests/python"
cp -r examples "$work/examples"
cd "$work/tests/python"
in_venv() {
    env -u PYTHONPATH -u VIRTUAL_ENV -u CARGO -u RUSTC -u CARGO_HOME -u RUSTUP_HOME \
        -u RUSTUP_TOOLCHAIN PATH="$clean" "$@"
}
in_venv bash -c '! command -v cargo && ! command -v rustc' \
    || { echo "cargo or rustc is still on the test PATH" >&2; exit 1; }
in_venv python -m pip install --quiet --disable-pip-version-check --upgrade pip
in_venv python -m pip install --quiet --disable-pip-version-check --only-binary granet \
    "${wheel}[test]"
# The package the tests import must be the installed one, not python/ of the source tree.
in_venv python - "$work/venv" <<'PY'
import sys, sysconfig
from pathlib import Path
import granet, granet._core
site = Path(sysconfig.get_paths()["purelib"]).resolve()
for module in (granet, granet._core):
    path = Path(module.__file__).resolve()
    assert path.is_relative_to(site), f"{module.__name__} imported from {path}, not {site}"
assert Path(sys.prefix).resolve() == Path(sys.argv[1]).resolve(), sys.prefix
print(f"granet {granet.__version__} from {Path(granet.__file__).parent}")
PY
in_venv python -m pytest -q -p no:cacheprovider .
in_venv python -m mypy.stubtest granet._core
