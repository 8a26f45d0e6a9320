"""Why an uncertified answer's solid set cannot be certified: the mechanisms it leaves.

Solves a scene with granet, takes the contacts its answer leaves shut (elongation within the
projection's cut, half the certificate's tolerance) as the solid set ``B``, and finds the
motions of the interior disks that keep every contact of ``B`` shut: the null space of the
solid rows ``R_B``, by block inverse iteration on ``R_Bᵀ R_B + εI`` and a singular value
decomposition of ``R_B V``. Along such a mechanism ``v`` no multiplier of a solid row does any
work (``R_B v = 0``), so the pre-stress's push along it, ``(R v)·(κθ − δ)``, must vanish at an
exact answer with that solid set. Where it does not, every certificate on ``B`` moves the
pre-stress by at least ``|push| / |R v|₁``: a lower bound on ``ε`` that no solve of the
multipliers can beat.

Then the energy is minimized along the mechanisms with every contact kept from overlapping (a
QP in as many unknowns as there are mechanisms, HiGHS): how far the answer moves, how much
energy that frees, and which open contacts shut on the way, with their elongation in granet's
answer. Those contacts join the solid set and the search starts again, round by round, until
the set leaves no mechanism; each round prints the largest reaction ``|push| / σ`` the null
vectors that are not mechanisms would ask for.

    pip install numpy scipy highspy pypardiso
    python benches/mechanisms.py SCENE.toml [--modes 16] [--iterations 8] [--rounds 6]

Results and their reading: docs/certificate.md, "When it is not verified".
"""

from __future__ import annotations

import argparse
import time
import warnings

import highspy
import numpy as np
import pypardiso
from scipy import sparse

import granet

# The projection's cut: a row is solid when its elongation is within this share of the
# certificate's tolerance (times the larger of 1 and the largest elongation).
CUT = 0.5 * 1e-10
# A singular value of R_B V below this (relative to |v| = 1) is a mechanism.
MECHANISM = 1e-9


def mechanisms(rb: sparse.csr_matrix, modes: int, iterations: int) -> tuple[np.ndarray, np.ndarray]:
    """The `modes` right singular vectors of `rb` with the smallest singular values, and those
    values, by block inverse iteration on ``rbᵀ rb + 1e-12 I`` (one factorization)."""
    n = rb.shape[1]
    a = (rb.T @ rb + 1e-12 * sparse.identity(n)).tocsr()
    solver = pypardiso.PyPardisoSolver()
    v = np.random.default_rng(0).standard_normal((n, modes))
    for _ in range(iterations):
        v, _ = np.linalg.qr(solver.solve(a, np.ascontiguousarray(v)))
    _, sigma, wt = np.linalg.svd(rb @ v, full_matrices=False)
    return v @ wt.T, sigma


def pushes(
    p: "granet.Problem", v: np.ndarray, theta: np.ndarray, solid: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``R v`` of each null vector, the pre-stress's push along it with the solid rows shut,
    and the lower bound ``|push| / |R v|₁`` that push sets on ε where ``R_B v = 0``."""
    rv = p.R @ v
    push = rv.T @ (p.kappa * np.where(solid, 0.0, theta) - p.delta)
    return rv, push, np.abs(push) / np.abs(rv).sum(axis=0)


def follow(
    g: np.ndarray, theta: np.ndarray, kappa: float, delta: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimizes the energy along the mechanisms (columns of ``g = R V``) with ``θ + g α >= 0``:
    the step ``α``, the rows that end up binding, and their multipliers."""
    k = g.shape[1]
    g = np.where(np.abs(g) < 1e-12, 0.0, g)
    rows = np.flatnonzero(np.abs(g).max(axis=1) > 0)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = k, len(rows)
    lp.col_cost_ = g.T @ (kappa * theta - delta)
    lp.col_lower_ = np.full(k, -highspy.kHighsInf)
    lp.col_upper_ = np.full(k, highspy.kHighsInf)
    a = sparse.csc_matrix(g[rows])
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = a.indptr, a.indices, a.data
    lp.row_lower_ = -np.maximum(theta[rows], 0.0)
    lp.row_upper_ = np.full(len(rows), highspy.kHighsInf)
    hessian = highspy.HighsHessian()
    lower = sparse.csc_matrix(np.tril(kappa * g.T @ g))
    hessian.dim_, hessian.format_ = k, highspy.HessianFormat.kTriangular
    hessian.start_, hessian.index_, hessian.value_ = lower.indptr, lower.indices, lower.data
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.passModel(lp)
    h.passHessian(hessian)
    h.run()
    solution = h.getSolution()
    duals = np.asarray(solution.row_dual)
    binding = np.abs(duals) > 0
    return np.asarray(solution.col_value), rows[binding], duals[binding]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("--modes", type=int, default=16, help="null vectors sought")
    parser.add_argument("--iterations", type=int, default=8, help="inverse iterations")
    parser.add_argument("--rounds", type=int, default=6, help="rounds of following them")
    args = parser.parse_args()

    scene = granet.Scene.from_file(args.scene)
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", granet.UncertifiedWarning)
        result = scene.solve()
    certificate = result.solver.certificate
    print(
        f"{args.scene}: solved in {time.perf_counter() - started:.1f} s, verified "
        f"{certificate.verified}, ε {certificate.epsilon:.1e}"
    )
    p = scene.problem()
    z = (result.displacements[p.interior] / p.length_scale).reshape(-1)
    theta = p.R @ z + p.a
    solid = theta <= CUT * max(1.0, np.abs(theta).max())
    rb = p.R[solid].tocsr()
    print(
        f"rows {p.R.shape[0]}, unknowns {p.R.shape[1]}, solid {solid.sum()}; pre-stress δ "
        f"from {p.delta.min():.2f} to {p.delta.max():.2f}"
    )

    started = time.perf_counter()
    v, sigma = mechanisms(rb, args.modes, args.iterations)
    rv, push, bound = pushes(p, v, theta, solid)
    print(f"null space of R_B: {time.perf_counter() - started:.1f} s")
    # Off a mechanism, a reaction of size |push| / σ along v balances the push.
    print(
        "| σ (R_B v) | push (R v)·(κθ − δ) | ε at least (σ = 0) | reaction to balance it, "
        "abs(push) / σ |"
    )
    print("|---|---|---|---|")
    for s, f, b in zip(sigma, push, bound):
        print(f"| {s:.1e} | {f:.2e} | {b:.1e} | {abs(f) / s:.1e} |")
    exact = sigma < MECHANISM
    print(
        f"{exact.sum()} mechanisms (σ < {MECHANISM:.0e}); the largest lower bound on ε among "
        f"them: {bound[exact].max() if exact.any() else 0.0:.1e}"
    )
    if not exact.any():
        return

    rounds(p, theta, solid, (v, sigma), args)


def energy(p: "granet.Problem", theta: np.ndarray) -> float:
    """The scaled problem's objective at elongations `theta`."""
    return 0.5 * p.kappa * theta @ theta - p.delta @ theta


def rounds(
    p: "granet.Problem",
    answer: np.ndarray,
    solid: np.ndarray,
    first: tuple[np.ndarray, np.ndarray],
    args: argparse.Namespace,
) -> None:
    """Follows the mechanisms round by round from the null space `first` of the solid set: the
    contacts that bind (and any open one pushed past zero) join the solid set, shut, until the
    set leaves no mechanism. Prints the first round's binding contacts, then a row a round."""
    theta = answer.copy()
    solid = solid.copy()
    table = []
    for k in range(args.rounds):
        v, sigma = first if k == 0 else mechanisms(p.R[solid].tocsr(), args.modes, args.iterations)
        rv, push, bound = pushes(p, v, theta, solid)
        exact = sigma < MECHANISM
        bound = bound[exact]
        near = (np.abs(push) / sigma)[~exact]
        row = f"| {k} | {solid.sum()} | {exact.sum()} | {bound.max() if exact.any() else 0.0:.1e} |"
        tail = f" {near.max() if len(near) else 0.0:.1e} |"
        if not exact.any():
            table.append(row + " | |" + tail)
            break
        alpha, binding, duals = follow(rv[:, exact], theta, p.kappa, p.delta)
        moved = theta + rv[:, exact] @ alpha
        if k == 0:
            print(
                f"along them: the answer moves by {np.abs(v[:, exact] @ alpha).max():.1e} (units "
                f"of the wall motion), the energy falls by "
                f"{energy(p, theta) - energy(p, moved):.1e}, and {len(binding)} contacts bind:"
            )
            print("| contact | elongation in granet's answer | multiplier |")
            print("|---|---|---|")
            for r, mu in zip(binding, duals):
                i, j = p.edges[r]
                print(f"| ({i}, {j}) | {answer[r]:.1e} | {mu:.1e} |")
        theta = moved
        joining = np.zeros(len(theta), dtype=bool)
        joining[binding] = True
        joining |= ~solid & (theta < 0.0)
        joining &= ~solid
        solid |= joining
        theta[solid] = 0.0
        shut = answer[joining]
        table.append(row + f" {joining.sum()} | {shut.min():.1e} to {shut.max():.1e} |" + tail)
    else:
        table.append(f"(stopped after {args.rounds} rounds)")
    print(
        "| round | solid | mechanisms | ε at least | contacts that join | their elongation in "
        "granet's answer | largest abs(push) / σ off the mechanisms |"
    )
    print("|---|---|---|---|---|---|---|")
    print("\n".join(table))

if __name__ == "__main__":
    main()
