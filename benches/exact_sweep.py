"""How often the exact mode verifies: a sweep of dilatant shear boxes, each solved by `granet run`.

    python benches/exact_sweep.py [--granet target/release/granet] [--sizes 16,24,32,48] [--each]

The boxes are the default scene's (the embedded shear box) with `nx = ny = size`, seeds 0-2,
jitters 0.02, 0.05, 0.1 and 0.2, and polydispersity 0 and 0.2: 96 scenes with the default
sizes, each solved in exact mode (`[solve] exact = true`) in its own process. Prints one line
per feasible scene that does not verify, the verified count (infeasible scenes, whose empty
constraint set clarabel certifies, and scenes rejected as bad input are counted apart), the
median and largest number of numeric factorizations of the verified ones, and the seconds of
all solve stages. With `--each`, also one line per feasible scene: its verdict, numeric
factorizations, interior-point iterations and solve seconds (to compare two builds box by box).
Standard library only.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCENE = """\
name = "sweep-{size}-{seed}-{jitter}-{poly}"

[packing]
generator = {{ kind = "hex", nx = {size}, ny = {size}, radius = 0.5, jitter = {jitter}, seed = {seed}, polydispersity = {poly} }}

[contacts]
rule = "delaunay"

[[groups]]
name = "bottom"
side = "bottom"

[[groups]]
name = "top"
side = "top"
translate = [0.05, 0.05]

[[groups]]
name = "left"
side = "left"
translate = [0.025, 0.025]

[[groups]]
name = "right"
side = "right"
translate = [0.025, 0.025]

[model]
d = 1.0e4
delta = {{ uniform = [0.5, 1.0], seed = 1 }}

[solve]
exact = true
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--granet", default="target/release/granet")
    parser.add_argument("--sizes", default="16,24,32,48")
    parser.add_argument("--each", action="store_true", help="one line per feasible scene")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    failures = []
    factorizations = []
    solve_seconds = 0.0
    infeasible = 0
    rejected = []
    total = 0
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            for seed in range(3):
                for jitter in (0.02, 0.05, 0.1, 0.2):
                    for poly in (0.0, 0.2):
                        total += 1
                        path = Path(tmp) / "scene.toml"
                        path.write_text(
                            SCENE.format(size=size, seed=seed, jitter=jitter, poly=poly)
                        )
                        out = Path(tmp) / "result.json"
                        run = subprocess.run(
                            [args.granet, "run", str(path), "--out", str(out)],
                            capture_output=True,
                            text=True,
                        )
                        what = f"size {size}, seed {seed}, jitter {jitter}, polydispersity {poly}"
                        if run.returncode == 2:
                            # Bad input: the wall motions make boundary particles overlap.
                            rejected.append(f"{what}: {run.stderr.strip()}")
                            continue
                        if run.returncode not in (0, 1) or not out.exists():
                            failures.append(f"{what}: exit {run.returncode}: {run.stderr.strip()}")
                            continue
                        report = json.loads(out.read_text())
                        out.unlink()
                        if str(report.get("status", "")).startswith("infeasible"):
                            # No optimum to certify; clarabel's Farkas certificate says so.
                            infeasible += 1
                            continue
                        seconds = sum(
                            s["seconds"] for s in report.get("stages", []) if s["name"] == "solve"
                        )
                        solve_seconds += seconds
                        certificate = (report.get("solver") or {}).get("certificate") or {}
                        if args.each:
                            print(
                                f"{what}: verified {bool(certificate.get('verified'))}, "
                                f"{certificate.get('factorizations', 0)} factorizations, "
                                f"{certificate.get('interior_point_iterations', 0)} interior, "
                                f"{seconds:.3f} s",
                                flush=True,
                            )
                        if certificate.get("verified"):
                            factorizations.append(certificate.get("factorizations", 0))
                        else:
                            failures.append(
                                f"{what}: status {report.get('status')}, "
                                f"{certificate.get('detail', 'no certificate')}"
                            )
    for line in rejected:
        print("rejected:", line)
    for line in failures:
        print("not verified:", line)
    feasible = total - infeasible - len(rejected)
    verified = feasible - len(failures)
    print(
        f"verified {verified} of {feasible} feasible scenes, {infeasible} infeasible, "
        f"{len(rejected)} rejected as bad input ({time.perf_counter() - started:.1f} s in all, "
        f"{solve_seconds:.1f} s in the solve stages)"
    )
    if factorizations:
        print(
            f"factorizations of the verified ones: median {statistics.median(factorizations):.0f}, "
            f"largest {max(factorizations)}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
