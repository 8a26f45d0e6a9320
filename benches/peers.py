"""granet beside the solvers a Python user would pick, on the same problem, in one run.

Each shear box (or scene file) is exported with ``Scene.problem()`` (the nondimensionalized QP
granet itself solves) and handed to clarabel, PIQP, OSQP, ProxQP, HiGHS and cvxpy + clarabel,
each at the same tolerance and in the lifted form (variables ``z`` and ``theta``,
``theta - R z = a``, ``theta >= 0``, a diagonal objective), and granet solves the scene
itself, certified and with its interior point alone. Every answer is measured against granet's
certified one: seconds, iterations, status, the relative objective gap and the constraint
violation ``max(0, -min(R z + a))`` in units of the wall motion.

    pip install numpy scipy clarabel piqp osqp proxsuite highspy cvxpy
    python benches/peers.py --sizes 1024,4096,10000,19881
    python benches/peers.py examples/scenes/shear-box-100.toml --solvers clarabel,piqp

Each solver runs in a process of its own, stopped after ``--time-limit`` seconds (the solvers'
own limits are set too where they have one); a solver that is not installed is skipped.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import time
from typing import Any, Callable

import numpy as np
from scipy import sparse

import granet


def lifted(p: granet.Problem) -> tuple[Any, np.ndarray, Any, np.ndarray, int, int]:
    """``min 1/2 x' P x + q' x`` over ``x = (z, theta)`` with ``A x = b`` for ``theta - R z = a``;
    ``theta >= 0`` is left to the caller. Returns ``(P, q, A_eq, b_eq, n2, m)``."""
    m, n2 = p.R.shape
    P = sparse.block_diag([sparse.csc_matrix((n2, n2)), p.kappa * sparse.eye(m)]).tocsc()
    q = np.concatenate([np.zeros(n2), -p.delta])
    A = sparse.hstack([-p.R, sparse.eye(m)]).tocsc()
    return P, q, A, p.a.copy(), n2, m


def objective(p: granet.Problem, theta: np.ndarray) -> float:
    return float(0.5 * p.kappa * theta @ theta - p.delta @ theta)


def run_clarabel(p: granet.Problem, tol: float, limit: float) -> dict[str, Any]:
    import clarabel

    P, q, A, b, n2, m = lifted(p)
    G = sparse.vstack([A, sparse.hstack([sparse.csc_matrix((m, n2)), -sparse.eye(m)])]).tocsc()
    h = np.concatenate([b, np.zeros(m)])
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = tol
    s.time_limit = limit
    solution = clarabel.DefaultSolver(
        P, q, G, h, [clarabel.ZeroConeT(m), clarabel.NonnegativeConeT(m)], s
    ).solve()
    x = np.asarray(solution.x)
    return {"z": x[:n2], "status": str(solution.status), "iterations": solution.iterations}


def run_piqp(p: granet.Problem, tol: float, limit: float) -> dict[str, Any]:
    import piqp

    P, q, A, b, n2, m = lifted(p)
    solver = piqp.SparseSolver()
    solver.settings.eps_abs = solver.settings.eps_rel = tol
    solver.settings.max_iter = 500
    x_lb = np.concatenate([np.full(n2, -np.inf), np.zeros(m)])
    x_ub = np.full(n2 + m, np.inf)
    solver.setup(P, q, A, b, x_l=x_lb, x_u=x_ub)
    status = solver.solve()
    return {"z": np.asarray(solver.result.x)[:n2], "status": str(status),
            "iterations": solver.result.info.iter}


def run_osqp(p: granet.Problem, tol: float, limit: float) -> dict[str, Any]:
    import osqp

    P, q, A, b, n2, m = lifted(p)
    bounds = sparse.hstack([sparse.csc_matrix((m, n2)), sparse.eye(m)]).tocsc()
    C = sparse.vstack([A, bounds]).tocsc()
    lower = np.concatenate([b, np.zeros(m)])
    upper = np.concatenate([b, np.full(m, np.inf)])
    solver = osqp.OSQP()
    solver.setup(P, q, C, lower, upper, eps_abs=tol, eps_rel=tol, verbose=False,
                 max_iter=200_000, time_limit=limit, polishing=True)
    r = solver.solve()
    z = np.asarray(r.x)[:n2] if r.x is not None else np.full(n2, np.nan)
    return {"z": z, "status": str(r.info.status), "iterations": r.info.iter}


def run_proxqp(p: granet.Problem, tol: float, limit: float) -> dict[str, Any]:
    import proxsuite

    P, q, A, b, n2, m = lifted(p)
    bounds = sparse.hstack([sparse.csc_matrix((m, n2)), sparse.eye(m)]).tocsc()
    qp = proxsuite.proxqp.sparse.QP(n2 + m, m, m)
    qp.settings.eps_abs = tol
    qp.settings.eps_rel = 0.0
    qp.settings.verbose = False
    qp.init(P, q, A, b, bounds, np.zeros(m), np.full(m, 1e20))
    qp.solve()
    return {"z": np.asarray(qp.results.x)[:n2], "status": str(qp.results.info.status),
            "iterations": qp.results.info.iter}


def run_highs(p: granet.Problem, tol: float, limit: float) -> dict[str, Any]:
    import highspy

    P, q, A, b, n2, m = lifted(p)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("time_limit", limit)
    h.setOptionValue("primal_feasibility_tolerance", tol)
    h.setOptionValue("dual_feasibility_tolerance", tol)
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_ = n2 + m
    lp.num_row_ = m
    lp.col_cost_ = q
    lp.col_lower_ = np.concatenate([np.full(n2, -inf), np.zeros(m)])
    lp.col_upper_ = np.full(n2 + m, inf)
    lp.row_lower_ = b
    lp.row_upper_ = b
    A = A.tocsc()
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr
    lp.a_matrix_.index_ = A.indices
    lp.a_matrix_.value_ = A.data
    model = highspy.HighsModel()
    model.lp_ = lp
    Pl = sparse.tril(P).tocsc()
    model.hessian_.dim_ = n2 + m
    model.hessian_.format_ = highspy.HessianFormat.kTriangular
    model.hessian_.start_ = Pl.indptr
    model.hessian_.index_ = Pl.indices
    model.hessian_.value_ = Pl.data
    h.passModel(model)
    h.run()
    x = np.asarray(h.getSolution().col_value)
    z = x[:n2] if len(x) == n2 + m else np.full(n2, np.nan)
    info = h.getInfo()
    return {"z": z, "status": h.modelStatusToString(h.getModelStatus()),
            "iterations": info.qp_iteration_count}


def run_cvxpy(p: granet.Problem, tol: float, limit: float) -> dict[str, Any]:
    import cvxpy as cp

    m, n2 = p.R.shape
    z = cp.Variable(n2)
    theta = cp.Variable(m)
    problem = cp.Problem(
        cp.Minimize(0.5 * p.kappa * cp.sum_squares(theta) - p.delta @ theta),
        [theta == p.R @ z + p.a, theta >= 0],
    )
    problem.solve(solver=cp.CLARABEL, tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol)
    iterations = problem.solver_stats.num_iters if problem.solver_stats else None
    return {"z": np.asarray(z.value), "status": str(problem.status), "iterations": iterations}


SOLVERS: dict[str, Callable[[granet.Problem, float, float], dict[str, Any]]] = {
    "clarabel": run_clarabel,
    "piqp": run_piqp,
    "osqp": run_osqp,
    "proxqp": run_proxqp,
    "highs": run_highs,
    "cvxpy+clarabel": run_cvxpy,
}


def shear_box(n: int) -> granet.Scene:
    """The hex shear box of ``granet bench certify`` with about ``n`` particles."""
    side = max(4, round(math.sqrt(n)))
    text = granet.DEFAULT_SCENE.replace("nx = 16, ny = 16", f"nx = {side}, ny = {side}")
    text = text.replace("seed = 0 }", "seed = 7 }").replace("tolerance = 1e-10", "tolerance = 1e-8")
    text = text.replace("order_parameter = [1]", "order_parameter = []")
    return granet.Scene.from_toml(text)


def measure(p: granet.Problem, reference: np.ndarray, z: np.ndarray) -> tuple[float, float]:
    """The relative objective gap to granet's certified answer and the constraint violation."""
    if z is None or not np.all(np.isfinite(z)):
        return math.nan, math.nan
    theta = p.R @ z + p.a
    ours = objective(p, p.R @ reference + p.a)
    gap = abs(objective(p, theta) - ours) / max(1.0, abs(ours))
    return gap, float(max(0.0, -theta.min()))


def _child(conn: Any, solver: str, p: granet.Problem, tol: float, limit: float) -> None:
    try:
        started = time.perf_counter()
        out = SOLVERS[solver](p, tol, limit)
        out["seconds"] = time.perf_counter() - started
        conn.send(("ok", out))
    except ImportError:
        conn.send(("missing", None))
    except Exception as e:  # a solver's own failure is a row, not a crash
        conn.send(("failed", repr(e)))


def run_in_process(
    solver: str, p: granet.Problem, tol: float, limit: float
) -> tuple[str, Any, float]:
    """Runs one solver in its own process, at most ``limit`` seconds (and a little to spare for
    setting up): ``(outcome, result, seconds)``, the seconds the solver's own (setup and solve,
    as the child measured them) when it finished."""
    receiver, sender = multiprocessing.Pipe(duplex=False)
    process = multiprocessing.Process(target=_child, args=(sender, solver, p, tol, limit))
    started = time.perf_counter()
    process.start()
    ready = receiver.poll(limit + 10.0)
    seconds = time.perf_counter() - started
    if not ready:
        process.kill()
        process.join()
        return "timeout", None, seconds
    outcome, result = receiver.recv()
    process.join()
    if outcome == "ok":
        seconds = result["seconds"]
    return outcome, result, seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", help="scene files (default: hex shear boxes)")
    parser.add_argument("--sizes", default="1024,4096", help="particle counts of the boxes")
    parser.add_argument("--solvers", default=",".join(SOLVERS), help="comma-separated")
    parser.add_argument("--tolerance", type=float, default=1e-8)
    parser.add_argument("--time-limit", type=float, default=120.0)
    args = parser.parse_args()
    scenes: list[tuple[str, granet.Scene]] = (
        [(path, granet.Scene.from_file(path)) for path in args.scenes]
        if args.scenes
        else [(f"hex {n}", shear_box(int(n))) for n in args.sizes.split(",")]
    )
    print(f"{'scene':<16} {'solver':<16} {'seconds':>9} {'iterations':>10}  {'status':<24} "
          f"{'objective gap':>13} {'violation':>10}")
    for name, scene in scenes:
        p = scene.problem()
        started = time.perf_counter()
        certified = scene.solve()
        seconds = time.perf_counter() - started
        reference = (certified.displacements[p.interior] / p.length_scale).reshape(-1)
        eps = certified.solver.certificate.epsilon
        print(f"{name:<16} {'granet':<16} {seconds:9.3f} {certified.solver.iterations:>10}  "
              f"{'certified, ε ' + format(eps, '.0e'):<24} {0.0:13.1e} "
              f"{measure(p, reference, reference)[1]:10.1e}")
        started = time.perf_counter()
        alone = scene.solve(tolerance=args.tolerance, exact=False, solver="ipm")
        seconds = time.perf_counter() - started
        z = (alone.displacements[p.interior] / p.length_scale).reshape(-1)
        gap, violation = measure(p, reference, z)
        print(f"{name:<16} {'granet ipm':<16} {seconds:9.3f} {alone.solver.iterations:>10}  "
              f"{alone.solver.status:<24} {gap:13.1e} {violation:10.1e}")
        for solver in args.solvers.split(","):
            outcome, out, seconds = run_in_process(solver, p, args.tolerance, args.time_limit)
            if outcome != "ok":
                detail = {"missing": "not installed", "timeout": f"stopped after {seconds:.0f} s"}
                print(f"{name:<16} {solver:<16} {detail.get(outcome, f'failed: {out}')}",
                      flush=True)
                continue
            gap, violation = measure(p, reference, out["z"])
            print(f"{name:<16} {solver:<16} {seconds:9.3f} {str(out['iterations']):>10}  "
                  f"{out['status'][:24]:<24} {gap:13.1e} {violation:10.1e}", flush=True)


if __name__ == "__main__":
    main()
