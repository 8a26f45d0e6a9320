"""Seconds a step of updated load paths, from their result JSON (docs/load-path.md, Speed).

    granet run --out path.json examples/scenes/path-10000.toml
    granet run --out percolates.json examples/scenes/path-10000-percolates.toml
    python examples/path_cost.py path.json percolates.json

One row a file: the mean and median seconds of a step (`path[].seconds`), the mean seconds of
its solve (`steps[].seconds`), and the mean of the rest of the step (assembly, states, forces,
bands, the contact rule, and percolation when asked); then the ratios of each later file to the
first.
"""

import json
import statistics
import sys


def summary(path):
    with open(path) as f:
        result = json.load(f)
    steps = result["path"]
    solves = {s["step"]: s["seconds"] for s in result["steps"]}
    total = [s["seconds"] for s in steps]
    solve = [solves[s["step"]] for s in steps]
    rest = [t - s for t, s in zip(total, solve)]
    return {
        "file": path,
        "steps": len(steps),
        "percolates": any(s.get("percolates") is not None for s in steps),
        "mean": statistics.mean(total),
        "median": statistics.median(total),
        "solve": statistics.mean(solve),
        "rest": statistics.mean(rest),
    }


def main(paths):
    rows = [summary(p) for p in paths]
    print(
        "| | steps | seconds a step, mean | median | solve, mean | rest of the step, mean |"
    )
    print("|---|---|---|---|---|---|")
    for r in rows:
        label = "with `percolates`" if r["percolates"] else "without"
        print(
            f"| {label} ({r['file']}) | {r['steps']} | {r['mean']:.2f} | {r['median']:.2f} "
            f"| {r['solve']:.2f} | {r['rest']:.3f} |"
        )
    for r in rows[1:]:
        base = rows[0]
        print(
            f"{r['file']} / {base['file']}: mean step {r['mean'] / base['mean']:.3f}, "
            f"median step {r['median'] / base['median']:.3f}, "
            f"rest {r['rest'] / base['rest']:.2f}, "
            f"rest minus rest {r['rest'] - base['rest']:.3f} s a step"
        )


if __name__ == "__main__":
    main(sys.argv[1:] or ["path.json", "percolates.json"])
