"""What the Python call adds over the Rust solve, measured in one run.

    python benches/python_overhead.py [--n 10000] [--repeats 5] [--json]

For a jittered hex shear box of about N disks it times, per repeat, ``scene.solve()`` from
Python plus reading every array a user reads (displacements, edges, elongation, reaction,
solid, states) against the Rust pipeline's own stage times for the same call (``build`` through
``output``, measured inside ``granet::run_detailed``). The overhead is the difference: cloning
the scene, releasing and retaking the GIL, and converting the results to numpy. Medians over
the repeats are reported.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

import granet

TOP_LEVEL = ("build", "checks", "assemble", "solve", "analysis", "output")


def measure(scene: granet.Scene) -> tuple[float, float]:
    start = time.perf_counter()
    result = scene.solve()
    for name in ("displacements", "edges", "elongation", "reaction", "solid", "states"):
        getattr(result, name)
    python = time.perf_counter() - start
    assert result.status == "optimal", result.message
    rust = sum(stage.seconds for stage in result.stages if stage.name in TOP_LEVEL)
    return python, rust


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000, help="about this many disks")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    side = max(3, round(math.sqrt(args.n)))
    scene = granet.Scene.hex(side, side, jitter=0.05, seed=1, shear=0.05, lift=0.05)
    measure(scene)  # warm up: page in the library, numpy
    rows = [measure(scene) for _ in range(args.repeats)]
    python = statistics.median(r[0] for r in rows)
    rust = statistics.median(r[1] for r in rows)
    overheads = [(p - r) / r for p, r in rows]
    report = {
        "particles": side * side,
        "repeats": args.repeats,
        "python_seconds": python,
        "rust_seconds": rust,
        "overhead_seconds": python - rust,
        "overhead_relative": statistics.median(overheads),
    }
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(
            f"N = {report['particles']}: Python call {python:.4f} s, Rust pipeline {rust:.4f} s, "
            f"overhead {python - rust:.4f} s = {100 * report['overhead_relative']:.2f}% "
            f"(median of {args.repeats})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
