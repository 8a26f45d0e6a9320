"""How the final state of an updated load path converges as the increment shrinks.

    python benches/load_path_convergence.py [--scene SCENE.toml] [--nx 10] [--steps 2,4,...]

For each K it solves the scene with ``[effects] geometry = "updated"`` and ``steps = K``
(the default scene at ``nx = ny`` when no file is given) and prints a Markdown table: the final
solid and broken counts, contacts made and lost on the way, the largest linearization error and
overlap of any step, and ``max |u_K - u_2K|`` over the particles with the ratio of successive
rows and the contacts whose state differs from the next row's (docs/load-path.md).
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

import granet


def scene_for(args: argparse.Namespace, steps: int) -> granet.Scene:
    if args.scene:
        data = granet.Scene.from_file(args.scene).to_dict()
    else:
        data = granet.Scene.default().to_dict()
        data["packing"]["generator"].update(nx=args.nx, ny=args.nx)
    data.setdefault("effects", {}).update(geometry="updated", steps=steps)
    return granet.Scene.from_dict(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", help="a scene file (default: the default scene)")
    parser.add_argument("--nx", type=int, default=10, help="disks a row of the default scene")
    parser.add_argument("--steps", default="2,4,8,16,32,64,128", help="the K, comma-separated")
    args = parser.parse_args()
    ks = [int(k) for k in args.steps.split(",")]
    runs: dict[int, Any] = {}
    for k in ks:
        result = scene_for(args, k).solve()
        states = {tuple(e): s for e, s in zip(result.edges.tolist(), result.states)}
        runs[k] = (np.asarray(result.displacements), states, result)
    print("| K | solid | broken | made | lost | max linearization error | max overlap "
          "| max \\|u_K − u_2K\\| | ratio | states that differ from 2K |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    previous = None
    for a, b in zip(ks, ks[1:] + [None]):
        u, states, result = runs[a]
        path = result.path
        row = (f"| {a} | {result.counts.solid} | {result.counts.broken} | {path['made'].sum()} "
               f"| {path['lost'].sum()} | {path['linearization_error'].max():.2e} "
               f"| {path['max_overlap'].max():.1e} |")
        if b is None:
            print(row + " | | |")
            break
        du = float(np.abs(u - runs[b][0]).max())
        flips = sum(1 for e, s in states.items() if runs[b][1].get(e, s) != s)
        ratio = "" if previous is None else f"{previous / du:.1f}"
        previous = du
        print(row + f" {du:.2e} | {ratio} | {flips} |")


if __name__ == "__main__":
    main()
