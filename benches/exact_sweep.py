"""How often the exact mode verifies: a sweep of dilatant shear boxes, each solved by `granet run`.

    python benches/exact_sweep.py [--granet target/release/granet] [--sizes 16,24,32,48] [--each]
                                  [--steps K] [--interior] [--d D]

The boxes are the default scene's (the embedded shear box) with `nx = ny = size`, seeds 0-2,
jitters 0.02, 0.05, 0.1 and 0.2, and polydispersity 0 and 0.2: 96 scenes with the default
sizes, each solved in exact mode (`[solve] exact = true`) in its own process. Prints one line
per feasible scene that does not verify, the verified count (infeasible scenes, whose empty
constraint set clarabel certifies, and scenes rejected as bad input are counted apart), the
median and largest number of numeric factorizations of the verified ones, and the seconds of
all solve stages. With `--each`, also one line per feasible scene: its verdict, numeric
factorizations, interior-point iterations and solve seconds (to compare two builds box by box).
With `--steps K` every box is solved in K load steps (`[effects] steps = K`): the counts are then
the whole run's, a box counts as verified only when every step verified, and the warm steps (2 to
K, each started from the step before) are summed apart: their factorizations, how many verified,
how many took more than two factorizations, and their seconds (each step's `seconds`). With
`--interior` the boxes are solved without the exact mode, by the default solver (`auto`: granet's
interior point at tolerance 1e-10, clarabel when that does not converge): the counts are then the
interior point's iterations of the boxes it solved, and the boxes that needed clarabel are listed.
`--d D` sets the model's `d` (1e4 by default; at `d = 1` the pre-stress is of the order of the
wall motion). Standard library only.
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
d = {d}
delta = {{ uniform = [0.5, 1.0], seed = 1 }}

[effects]
steps = {steps}

[solve]
exact = {exact}
tolerance = 1e-10
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--granet", default="target/release/granet")
    parser.add_argument("--sizes", default="16,24,32,48")
    parser.add_argument("--each", action="store_true", help="one line per feasible scene")
    parser.add_argument("--steps", type=int, default=1, help="load steps per box")
    parser.add_argument(
        "--interior", action="store_true", help="the default solver instead of the exact mode"
    )
    parser.add_argument("--d", type=float, default=1.0e4, help="the model's d")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    failures = []
    # Per box: factorizations (exact mode) or interior-point iterations (`--interior`).
    counts = []
    solve_seconds = 0.0
    infeasible = 0
    rejected = []
    total = 0
    # The warm load steps (2..K): factorizations, count, verified, more than two factorizations,
    # seconds.
    warm = {"factorizations": 0, "steps": 0, "verified": 0, "costly": 0, "seconds": 0.0}
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            for seed in range(3):
                for jitter in (0.02, 0.05, 0.1, 0.2):
                    for poly in (0.0, 0.2):
                        total += 1
                        path = Path(tmp) / "scene.toml"
                        path.write_text(
                            SCENE.format(
                                size=size,
                                seed=seed,
                                jitter=jitter,
                                poly=poly,
                                steps=args.steps,
                                d=repr(args.d),
                                exact=str(not args.interior).lower(),
                            )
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
                        solver = report.get("solver") or {}
                        if args.interior:
                            # Converged in granet's interior point, or clarabel after it.
                            ours = solver.get("name") == "ipm"
                            if args.each:
                                print(
                                    f"{what}: {solver.get('name')}, "
                                    f"{solver.get('iterations')} iterations, {seconds:.3f} s",
                                    flush=True,
                                )
                            if ours and report.get("status") == "optimal":
                                counts.append(solver.get("iterations", 0))
                            else:
                                failures.append(
                                    f"{what}: status {report.get('status')}, {solver.get('detail')}"
                                )
                            continue
                        certificate = solver.get("certificate") or {}
                        steps = report.get("steps") or []
                        count = certificate.get("factorizations", 0)
                        if steps:
                            count = sum(s.get("factorizations") or 0 for s in steps)
                        warm_counts = [s.get("factorizations") or 0 for s in steps[1:]]
                        for s, c in zip(steps[1:], warm_counts):
                            warm["factorizations"] += c
                            warm["steps"] += 1
                            warm["verified"] += bool(s.get("verified"))
                            warm["costly"] += c > 2
                            warm["seconds"] += s.get("seconds") or 0.0
                        if args.each:
                            print(
                                f"{what}: verified {bool(certificate.get('verified'))}, "
                                f"{count} factorizations, "
                                f"{certificate.get('interior_point_iterations', 0)} interior, "
                                f"{seconds:.3f} s"
                                + (f", warm steps {warm_counts}" if steps else ""),
                                flush=True,
                            )
                        # A box in load steps counts as verified when every step verified
                        # (the last step's certificate is the run's; an earlier step that
                        # did not verify is named).
                        unverified = [s.get("step") for s in steps if not s.get("verified")]
                        if certificate.get("verified") and not unverified:
                            counts.append(count)
                        elif certificate.get("verified"):
                            failures.append(f"{what}: load steps {unverified} not verified")
                        else:
                            failures.append(
                                f"{what}: status {report.get('status')}, "
                                f"{certificate.get('detail', 'no certificate')}"
                            )
    for line in rejected:
        print("rejected:", line)
    for line in failures:
        print("not solved by the interior point:" if args.interior else "not verified:", line)
    feasible = total - infeasible - len(rejected)
    verified = feasible - len(failures)
    print(
        f"{'interior point converged on' if args.interior else 'verified'} {verified} of "
        f"{feasible} feasible scenes, {infeasible} infeasible, "
        f"{len(rejected)} rejected as bad input ({time.perf_counter() - started:.1f} s in all, "
        f"{solve_seconds:.1f} s in the solve stages)"
    )
    if counts:
        what = "interior-point iterations of those" if args.interior else (
            "factorizations of the verified ones"
        )
        print(
            f"{what}: median {statistics.median(counts):.0f}, "
            f"largest {max(counts)}, {sum(counts)} in all"
        )
    if warm["steps"]:
        print(
            f"warm steps: {warm['steps']}, {warm['verified']} verified, "
            f"{warm['factorizations']} factorizations, {warm['costly']} with more than two, "
            f"{warm['seconds']:.1f} s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
