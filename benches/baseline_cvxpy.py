"""The same scene solved the way a Python user would without granet, timed beside `granet run`.

    python benches/baseline_cvxpy.py [--n 16384] [--granet target/release/granet]
                                     [--uncertified [--solver auto|clarabel|ipm]]

Writes one scene file (a dilatant shear box with every particle, group and δ explicit, so that
both sides read the same data), then times, each as a whole process from reading the file:

- the baseline: tomllib, scipy.spatial.Delaunay for the contact graph, scipy.sparse for the
  rigidity matrix, cvxpy with the CLARABEL solver for the QP (the scaled objective of docs/model.md,
  as a careful user would write it), contact states from θ;
- `granet run SCENE --out RESULT.json` (certified, the default; with `--uncertified` one solve
  without the certificate: `auto`, granet's interior point, then clarabel if it does not
  converge, or `--solver clarabel` or `ipm` for one of them).

Prints both times, their ratio and how far the two answers differ (displacements over the wall
scale, and contact states). Needs numpy, scipy and cvxpy (`pip install numpy scipy cvxpy`).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def write_scene(path: Path, n: int, exact: bool, solver: str = "auto", seed: int = 3) -> None:
    """A jittered hex shear box of about `n` disks, every datum explicit."""
    import numpy as np

    side = max(4, int(round(n**0.5)))
    rng = np.random.default_rng(seed)
    radius = 0.5
    spacing = 2 * radius
    pts = []
    for row in range(side):
        for col in range(side):
            x = col * spacing + (0.5 * spacing if row % 2 else 0.0)
            y = row * spacing * 3**0.5 / 2
            r, phi = 0.05 * spacing * np.sqrt(rng.random()), 2 * np.pi * rng.random()
            pts.append((float(x + r * np.cos(phi)), float(y + r * np.sin(phi)), radius))

    def ids(pred) -> list[int]:
        return [k for k in range(side * side) if pred(k // side, k % side)]

    bottom = ids(lambda r, c: r == 0)
    top = ids(lambda r, c: r == side - 1)
    left = ids(lambda r, c: c == 0 and 0 < r < side - 1)
    right = ids(lambda r, c: c == side - 1 and 0 < r < side - 1)
    gamma, lift = 0.05, 0.05
    lines = [
        f'name = "baseline-{side * side}"',
        "",
        "[packing]",
        "particles = [" + ", ".join(f"[{x!r}, {y!r}, {r!r}]" for x, y, r in pts) + "]",
        "",
        "[contacts]",
        'rule = "delaunay"',
        "",
    ]
    for name, members, c in [
        ("bottom", bottom, (0.0, 0.0)),
        ("top", top, (gamma, lift)),
        ("left", left, (gamma / 2, lift / 2)),
        ("right", right, (gamma / 2, lift / 2)),
    ]:
        lines += [
            "[[groups]]",
            f'name = "{name}"',
            "particles = [" + ", ".join(map(str, members)) + "]",
            f"translate = [{c[0]!r}, {c[1]!r}]",
            "",
        ]
    lines += [
        "[model]",
        "d = 1.0e4",
        "delta = 0.75",
        "",
        "[solve]",
        "tolerance = 1e-8",
        f"exact = {'true' if exact else 'false'}",
        f'solver = "{solver}"',
        "",
        "[outputs]",
        "contacts = true",
        "theorem = false",
        "",
    ]
    path.write_text("\n".join(lines))


def baseline(path: Path) -> dict:
    """Reads the scene and solves it with scipy + cvxpy + clarabel; returns u and θ."""
    import tomllib

    import cvxpy as cp
    import numpy as np
    import scipy.sparse as sp
    from scipy.spatial import Delaunay

    scene = tomllib.loads(path.read_text())
    p = np.array(scene["packing"]["particles"], dtype=float)
    x = p[:, :2]
    n = len(x)
    tri = Delaunay(x)
    edges = set()
    for a, b, c in tri.simplices:
        for i, j in ((a, b), (b, c), (a, c)):
            edges.add((min(i, j), max(i, j)))
    edges = np.array(sorted(edges))
    q = x[edges[:, 1]] - x[edges[:, 0]]
    q /= np.linalg.norm(q, axis=1)[:, None]
    u_b = np.zeros((n, 2))
    boundary = np.zeros(n, dtype=bool)
    for g in scene["groups"]:
        ids = np.array(g["particles"])
        u_b[ids] = g.get("translate", [0.0, 0.0])
        boundary[ids] = True
    interior = np.flatnonzero(~boundary)
    col = -np.ones(n, dtype=int)
    col[interior] = np.arange(len(interior))
    e = len(edges)
    rows, cols, vals = [], [], []
    for end, sign in ((0, -1.0), (1, 1.0)):
        k = col[edges[:, end]]
        keep = k >= 0
        r = np.flatnonzero(keep)
        for comp in (0, 1):
            rows.append(r)
            cols.append(2 * k[keep] + comp)
            vals.append(sign * q[keep, comp])
    R = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(e, 2 * len(interior)),
    )
    a = np.einsum("ij,ij->i", u_b[edges[:, 1]] - u_b[edges[:, 0]], q)
    d = float(scene["model"]["d"])
    delta = scene["model"]["delta"]
    delta = np.full(e, float(delta)) if np.isscalar(delta) else np.asarray(delta, float)
    s = max(np.abs(u_b).max(), 1e-300)  # the wall scale, as docs/model.md "Scaling" advises
    z = cp.Variable(2 * len(interior))
    theta = R @ z + a / s
    kappa = s / d
    objective = cp.Minimize(0.5 * kappa * cp.sum_squares(theta) - delta @ theta)
    problem = cp.Problem(objective, [theta >= 0])
    problem.solve(solver=cp.CLARABEL)
    zt = np.asarray(z.value) * s
    u = u_b.copy()
    u[interior] = zt.reshape(-1, 2)
    th = R @ zt + a
    return {"edges": edges, "u": u, "theta": th, "status": problem.status, "scale": s}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=16384)
    ap.add_argument("--granet", default="target/release/granet")
    ap.add_argument(
        "--uncertified", action="store_true", help="granet without the certificate"
    )
    ap.add_argument(
        "--solver", choices=["auto", "clarabel", "ipm"], default="auto", help="granet's [solve] solver (with --uncertified)"
    )
    args = ap.parse_args()
    import numpy as np

    with tempfile.TemporaryDirectory() as tmp:
        scene = Path(tmp) / "scene.toml"
        write_scene(scene, args.n, not args.uncertified, args.solver)
        out = Path(tmp) / "result.json"
        t0 = time.perf_counter()
        done = subprocess.run([args.granet, "run", str(scene), "--out", str(out)], capture_output=True, text=True)
        t_granet = time.perf_counter() - t0
        if done.returncode not in (0, 1):
            print(done.stderr, file=sys.stderr)
            return 1
        # The baseline in a fresh interpreter, so that its imports are timed as a user pays them.
        code = (
            "import sys, time, pickle; sys.path.insert(0, %r); t = time.perf_counter(); "
            "import baseline_cvxpy as b; from pathlib import Path; "
            "r = b.baseline(Path(%r)); r['seconds'] = time.perf_counter() - t; "
            "sys.stdout.buffer.write(pickle.dumps(r))"
        ) % (str(Path(__file__).parent), str(scene))
        t0 = time.perf_counter()
        child = subprocess.run([sys.executable, "-c", code], capture_output=True)
        t_base = time.perf_counter() - t0
        if child.returncode != 0:
            print(child.stderr.decode(), file=sys.stderr)
            return 1
        import pickle

        base = pickle.loads(child.stdout)
        report = json.loads(out.read_text())
    u_g = np.array(report["displacements"])
    du = np.abs(u_g - base["u"]).max() / base["scale"]
    ours = [(c["i"], c["j"]) for c in report["contacts"]]
    same_graph = ours == [tuple(e) for e in base["edges"].tolist()]
    print(f"scene: {report['particles']} particles, {report['edges']} contacts")
    print(f"granet run ({report['solver']['name']}): {t_granet:.2f} s (whole process)")
    print(f"scipy + cvxpy + clarabel: {t_base:.2f} s (whole process; status {base['status']})")
    print(f"ratio: {t_base / t_granet:.1f}x")
    print(f"same contact graph: {same_graph}; max |u_granet - u_cvxpy| / wall scale = {du:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
