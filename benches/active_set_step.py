"""How many pivots a warm-started active-set method needs for one load-path step.

Reads the archives of ``granet export --steps --out DIR SCENE`` (each step's problem with
granet's certified answer) and solves each step again with a parametric active-set method
started from the previous step's basis, counting its breakpoints and linear solves. The
basis of the first step is a vertex of its certified multiplier face, found by HiGHS.

The method: the step's data ``(a, δ)`` are first modified so that the working set's
equality-constrained solution is an exact, strictly complementary KKT point (open rows lifted to
a small random positive elongation, shut rows' multipliers raised to a small random positive
value); the data then move linearly back to the step's own, and at each breakpoint one row is
added, dropped or exchanged for a row it depends on (a dual ratio test). The KKT matrix of the
starting working set is factored once (SuperLU); every change of the working set borders it,
with a dense Schur complement, until 300 changes call for a new factor.

    pip install numpy scipy highspy
    granet export --steps --out /tmp/steps examples/scenes/path-10000.toml
    python benches/active_set_step.py /tmp/steps --last 4
    python benches/active_set_step.py /tmp/steps --first 6 --last 7

A step that granet does not certify (``solid`` all -1) is solved all the same and compared by
its elongations only.

Results and their reading: docs/load-path.md, "A warm active-set step".
"""

from __future__ import annotations

import argparse
import pathlib
import time
from typing import Any

import numpy as np
from scipy import sparse
from scipy.sparse import linalg as splinalg

import granet


class Bordered:
    """Solves with the KKT matrix of a working set: one LU of the base set's, bordered by the
    rows added and dropped since (a dropped row's multiplier is held at zero)."""

    def __init__(self, G: Any, R: Any, base: list[int]) -> None:
        self.R, self.m = R, R.shape[1]
        self.base = np.asarray(base, dtype=int)
        Rb = R[self.base]
        self.K = sparse.bmat([[G, Rb.T], [Rb, None]], format="csc")
        started = time.perf_counter()
        self.lu = splinalg.splu(self.K, permc_spec="COLAMD")
        self.factor_seconds = time.perf_counter() - started
        self.solve_seconds = 0.0
        self.position = {int(r): i for i, r in enumerate(self.base)}
        self.border: list[tuple[str, int]] = []
        self.columns: list[np.ndarray] = []
        self.images: list[np.ndarray] = []
        self.solves = 0

    def _solve_base(self, b: np.ndarray) -> np.ndarray:
        """One solve with the base factor and one step of refinement (two triangular pairs)."""
        self.solves += 1
        started = time.perf_counter()
        x = self.lu.solve(b)
        x += self.lu.solve(b - self.K @ x)
        self.solve_seconds += time.perf_counter() - started
        return x

    def _border(self, kind: str, r: int) -> None:
        v = np.zeros(self.K.shape[0])
        if kind == "add":
            row = self.R[r]
            v[row.indices] = row.data
        else:
            v[self.m + self.position[r]] = 1.0
        self.border.append((kind, r))
        self.columns.append(v)
        self.images.append(self._solve_base(v))

    def _unborder(self, kind: str, r: int) -> bool:
        if (kind, r) not in self.border:
            return False
        i = self.border.index((kind, r))
        del self.border[i], self.columns[i], self.images[i]
        return True

    def add(self, r: int) -> None:
        if not self._unborder("drop", r):
            self._border("add", r)

    def drop(self, r: int) -> None:
        if not self._unborder("add", r):
            self._border("drop", r)

    def working(self) -> list[int]:
        dropped = {r for kind, r in self.border if kind == "drop"}
        added = [r for kind, r in self.border if kind == "add"]
        return [int(r) for r in self.base if int(r) not in dropped] + added

    def solve(self, bz: np.ndarray, ba: np.ndarray) -> tuple[np.ndarray, dict[int, float]]:
        """``G x + R_Wᵀ w = bz``, ``R_W x = ba[W]``: returns ``x`` and ``w`` by row."""
        xb = self._solve_base(np.concatenate([bz, ba[self.base]]))
        y = np.zeros(0)
        x = xb
        if self.border:
            V, U = np.array(self.columns).T, np.array(self.images).T
            c = np.array([ba[r] if kind == "add" else 0.0 for kind, r in self.border])
            y = np.linalg.solve(V.T @ U, V.T @ xb - c)
            x = xb - U @ y
        dropped = {r for kind, r in self.border if kind == "drop"}
        w = {int(r): x[self.m + i] for i, r in enumerate(self.base) if int(r) not in dropped}
        for j, (kind, r) in enumerate(self.border):
            if kind == "add":
                w[r] = y[j]
        return x[: self.m], w


def vertex_basis(R: Any, a: np.ndarray, delta: np.ndarray, kappa: float, z: np.ndarray,
                 solid: np.ndarray) -> np.ndarray:
    """The basic rows of a vertex of ``{λ_B >= 0 : R_Bᵀ λ_B = Rᵀ(κθ - δ)}`` (HiGHS)."""
    import highspy  # type: ignore[import-not-found,unused-ignore]

    B = np.flatnonzero(solid == 1)
    theta = R @ z + a
    M = R[B].T.tocsc()
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("primal_feasibility_tolerance", 1e-10)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = len(B), M.shape[0]
    lp.col_cost_ = np.zeros(len(B))
    lp.col_lower_ = np.zeros(len(B))
    lp.col_upper_ = np.full(len(B), highspy.kHighsInf)
    g = R.T @ (kappa * theta - delta)
    lp.row_lower_, lp.row_upper_ = g, g
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = M.indptr, M.indices, M.data
    h.passModel(lp)
    h.run()
    status = np.array([int(s) for s in h.getBasis().col_status])
    return B[status == int(highspy.HighsBasisStatus.kBasic)]


def homotopy(R: Any, a: np.ndarray, delta: np.ndarray, kappa: float, W: list[int],
             tol: float = 1e-10, eps: float = 1e-7, refactor: int = 300, seed: int = 1,
             max_breakpoints: int = 5000) -> tuple[np.ndarray, dict[int, float], list[int], dict]:
    E, m = R.shape
    G = (kappa * (R.T @ R)).tocsc()
    count: dict[str, Any] = dict(breakpoints=0, adds=0, drops=0, exchanges=0, factorizations=1,
                                 solves=0, factor_seconds=0.0, solve_seconds=0.0)
    B = Bordered(G, R, W)

    def eqp(a_t: np.ndarray, d_t: np.ndarray) -> tuple[np.ndarray, dict[int, float]]:
        z, w = B.solve(-(R.T @ (kappa * a_t - d_t)), -a_t)
        return z, {r: -v for r, v in w.items()}

    z, lam = eqp(a, delta)
    theta = R @ z + a
    shut = np.zeros(E, bool)
    shut[list(lam)] = True
    rng = np.random.default_rng(seed)
    scale = max([abs(v) for v in lam.values()] + [1.0])
    lift = np.where(~shut, np.maximum(0.0, -theta) + eps * rng.uniform(1, 2, E), 0.0)
    a0, d0 = a + lift, delta + kappa * lift
    for r, v in lam.items():
        d0[r] += min(v, 0.0) - eps * scale * rng.uniform(1, 2)
    count["start_violated"] = int((theta < -tol).sum())
    count["start_negative"] = int(sum(v < 0 for v in lam.values()))
    da, dd = a - a0, delta - d0
    moved: set[int] = set()
    t = 0.0
    while t < 1.0 and count["breakpoints"] < max_breakpoints:
        a_t, d_t = a0 + t * da, d0 + t * dd
        z, lam = eqp(a_t, d_t)
        theta = R @ z + a_t
        dz, dw = B.solve(-(R.T @ (kappa * da - dd)), -da)
        dtheta = R @ dz + da
        shut[:] = False
        shut[list(lam)] = True
        falling = ~shut & (dtheta < 0)
        tau = np.full(E, np.inf)
        tau[falling] = (np.maximum(theta[falling], -tol) + tol) / -dtheta[falling]
        r_add = int(np.argmin(tau))
        t_drop, r_drop = np.inf, -1
        for r, v in dw.items():
            if v > 0:  # dλ = -dw < 0
                step = (max(lam[r], 0.0) + 1e-2 * tol) / v
                if step < t_drop:
                    t_drop, r_drop = step, r
        step = min(tau[r_add], t_drop)
        if step >= 1.0 - t:
            t = 1.0
            break
        t += step
        count["breakpoints"] += 1
        if t_drop <= tau[r_add]:
            B.drop(r_drop)
            moved.add(r_drop)
            count["drops"] += 1
        else:
            z, lam = eqp(a0 + t * da, d0 + t * dd)
            n = np.zeros(m)
            row = R[r_add]
            n[row.indices] = row.data
            s, xi = B.solve(n, np.zeros(E))
            if np.abs(G @ s).max() > 1e-7 * np.abs(n).max():
                B.add(r_add)
                moved.add(r_add)
                count["adds"] += 1
            else:  # n_r = Σ ξ_j n_j: exchange with the row the dual ratio test picks
                big = max(abs(v) for v in xi.values())
                positive = [(r, v) for r, v in xi.items() if v > 1e-9 * big]
                if not positive:
                    count["infeasible"] = 1
                    break
                bound = min((max(lam[r], 0.0) + 1e-12) / v for r, v in positive)
                _, j = max((v, r) for r, v in positive if max(lam[r], 0.0) / v <= bound)
                B.drop(j)
                B.add(r_add)
                moved |= {j, r_add}
                count["exchanges"] += 1
        if len(B.border) > refactor:
            count["solves"] += B.solves
            count["factor_seconds"] += B.factor_seconds
            count["solve_seconds"] += B.solve_seconds
            B = Bordered(G, R, B.working())
            count["factorizations"] += 1
    count["finished"] = int(t >= 1.0)
    z, lam = eqp(a, delta)
    count["solves"] += B.solves
    count["factor_seconds"] += B.factor_seconds
    count["solve_seconds"] += B.solve_seconds
    count["joined"] = len(set(B.working()) - set(int(r) for r in W))
    count["distinct"] = len(moved)
    return z, lam, B.working(), count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("steps", type=pathlib.Path, help="the directory granet export --steps wrote")
    parser.add_argument("--first", type=int, default=1,
                        help="the step whose certified face gives the first basis")
    parser.add_argument("--last", type=int, default=4, help="the last step to solve again")
    parser.add_argument("--eps", type=float, default=1e-7, help="the starting point's margin")
    args = parser.parse_args()
    archives = sorted(args.steps.glob("step*.npz"))[args.first - 1 : args.last]
    print("| step | changed | breakpoints (add / drop / exchange) | solves | factors "
          "| solid rows unlike granet's | max abs z - z_granet | min theta | min lambda "
          "| stationarity | rows into the basis, net | rows moved | factor s | solve s | s |")
    print("|---" * 15 + "|")
    W: list[int] = []
    previous = None
    for k, path in enumerate(archives, start=args.first):
        p = granet.load_problem(path)
        with np.load(path) as f:
            z_ref, solid_ref = f["z"], f["solid"]
        if k == args.first:
            started = time.perf_counter()
            W = list(vertex_basis(p.R, p.a, p.delta, p.kappa, z_ref, solid_ref))
            basis_seconds, basis_rows = time.perf_counter() - started, len(W)
        started = time.perf_counter()
        z, lam, W, c = homotopy(p.R, p.a, p.delta, p.kappa, W, eps=args.eps)
        seconds = time.perf_counter() - started
        theta = p.R @ z + p.a
        lam_all = np.zeros(len(p.a))
        for r, v in lam.items():
            lam_all[r] = v
        solid = (theta <= 1e-10).astype(np.int8)
        certified = solid_ref.min() >= 0
        changed = ("" if previous is None or not certified or previous.min() < 0
                   else str(int((solid_ref != previous).sum())))
        previous = solid_ref
        unlike = str(int((solid != solid_ref).sum())) if certified else "not certified"
        residual = p.R.T @ (p.kappa * theta - p.delta - lam_all)
        stationarity = np.abs(residual).max() / max(1.0, np.abs(lam_all).max())
        print(f"| {k} | {changed} | {c['breakpoints']} ({c['adds']} / {c['drops']} / "
              f"{c['exchanges']}){'' if c['finished'] else ' unfinished'} | {c['solves']} | "
              f"{c['factorizations']} | {unlike} | {np.abs(z - z_ref).max():.1e} | "
              f"{theta.min():.1e} | {lam_all.min():.1e} | {stationarity:.1e} | {c['joined']} | "
              f"{c['distinct']} | {c['factor_seconds'] / c['factorizations']:.2f} | "
              f"{c['solve_seconds'] / c['solves']:.4f} | {seconds:.0f} |", flush=True)
    if archives:
        print(f"\nthe first basis, {basis_rows} rows: HiGHS in {basis_seconds:.0f} s")
        N = (p.R.T @ p.R + 1e-12 * sparse.eye(p.R.shape[1])).tocsc()
        started = time.perf_counter()
        lu = splinalg.splu(N, permc_spec="MMD_AT_PLUS_A")
        factor = time.perf_counter() - started
        started = time.perf_counter()
        lu.solve(np.ones(N.shape[0]))
        print(f"\nthe normal matrix RᵀR of the last step (the pattern the interior point factors at "
              f"every iteration), by the same SuperLU: factor {factor:.2f} s, solve "
              f"{time.perf_counter() - started:.4f} s")


if __name__ == "__main__":
    main()
