"""``granet fuzz`` and ``granet stress`` campaigns with their cases run on Dask.

The core keeps the orchestration (which cases, which shrinks and probes, the counting) and Dask
runs the independent pieces, so a campaign on Dask gives the same cases, counterexamples and
counts as the single-machine command for the same seed; only the seconds differ. Needs the
``dask`` extra (``pip install granet[dask]``); every worker needs granet installed.

From the shell::

    python -m granet campaign fuzz --cases 1000 --seed 0 [--scheduler ADDRESS] [--json]
    python -m granet campaign stress --cases 1000 --seed 0 [--scheduler ADDRESS] [--json]
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Optional, Sequence

from granet import _core

__all__ = ["fuzz", "stress", "main"]


def _quiet_worker() -> None:
    """Keeps the core's per-case warnings (counted in the summary) off a worker's stderr,
    unless the worker's logging was configured."""
    logger = logging.getLogger("granet")
    if logger.level == logging.NOTSET:
        logger.setLevel(logging.ERROR)


def _fuzz_tasks(settings: str, tasks: list[str]) -> list[str]:
    """Runs a batch of fuzz tasks on a worker."""
    from granet import _core as core

    _quiet_worker()
    return [core.fuzz_task(settings, task) for task in tasks]


def _stress_cases(settings: str, cases: list[int]) -> list[str]:
    """Runs a batch of stress cases on a worker."""
    from granet import _core as core

    _quiet_worker()
    return [core.stress_case(settings, index) for index in cases]


@contextmanager
def _client(client: Any, scheduler: Optional[str], workers: Optional[int]) -> Iterator[Any]:
    """The client to run on, as for sweeps (:func:`granet.sweeps.connect`), closed afterwards."""
    from granet.sweeps import connect

    connected, started = connect(client, scheduler, workers)
    try:
        yield connected
    finally:
        for thing in started:
            thing.close()


def _workers(client: Any) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def _mapped(client: Any, run: Callable[[str, list[Any]], list[str]], settings: str,
            items: Sequence[Any]) -> list[str]:
    """Runs `items` in batches on the client's workers; results in item order. A batch whose
    worker dies is rerun elsewhere."""
    items = list(items)
    if not items:
        return []
    size = max(1, min(16, math.ceil(len(items) / (4 * _workers(client)))))
    batches = [items[k:k + size] for k in range(0, len(items), size)]
    futures = client.map(run, [settings] * len(batches), batches, pure=False, retries=3)
    return [out for batch in client.gather(futures) for out in batch]


def _settings_json(what: str, cases: int, seed: int, options: dict[str, Any]) -> str:
    for key, value in (("cases", cases), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ValueError(f"{what}.{key}: {value!r} is not a non-negative integer")
    return json.dumps({"cases": cases, "seed": seed, **options})


def fuzz(cases: int = 100, seed: int = 0, *, client: Any = None, scheduler: Optional[str] = None,
         workers: Optional[int] = None, **options: Any) -> dict[str, Any]:
    """Run the property campaign of ``granet fuzz`` with its cases on Dask.

    Parameters
    ----------
    cases, seed : int
        As ``granet fuzz --cases --seed``: the same seed gives the same campaign.
    client : dask.distributed.Client, optional
        Where to run; default: a client of `scheduler`, or a ``LocalCluster`` of `workers`
        processes on this machine.
    scheduler : str, optional
        The address of a running Dask scheduler.
    workers : int, optional
        Processes of the local cluster (default: Dask's choice, one per core).
    **options
        The other settings of ``granet fuzz``: ``drop``, ``out``, ``max_side``, ``d``,
        ``shrink_iterations``, ``max_counterexamples``, ``d_probes``.

    Returns
    -------
    dict
        The campaign as ``granet fuzz --json`` prints it, with ``"summary"``, the text it prints
        without ``--json``.
    """
    settings = _settings_json("fuzz", cases, seed, options)
    with _client(client, scheduler, workers) as c:
        text, summary = _core.fuzz_campaign(
            settings, _workers(c), lambda phase, tasks: _mapped(c, _fuzz_tasks, settings, tasks)
        )
    campaign: dict[str, Any] = json.loads(text)
    campaign["summary"] = summary
    return campaign


def stress(cases: int = 1000, seed: int = 0, *, client: Any = None,
           scheduler: Optional[str] = None, workers: Optional[int] = None,
           **options: Any) -> dict[str, Any]:
    """Run the campaign of ``granet stress`` with its cases on Dask.

    Parameters
    ----------
    cases, seed : int
        As ``granet stress --cases --seed``: case ``k`` is generated from the seed and ``k``.
    client, scheduler, workers
        As in :func:`fuzz`.
    **options
        The other settings of ``granet stress``: ``max_side``, ``exact_fraction``,
        ``kkt_limit``, ``list_limit``.

    Returns
    -------
    dict
        The counts as ``granet stress --json`` prints them, with ``"table"``, the text it
        prints without ``--json``, and ``"passed"``, whether ``granet stress`` would exit 0.
    """
    _settings_json("stress", cases, seed, options)
    with _client(client, scheduler, workers) as c:
        # The report's thread count is the workers'.
        settings = _settings_json("stress", cases, seed, {**options, "threads": _workers(c)})
        text, table, passed = _core.stress_campaign(
            settings, lambda indices: _mapped(c, _stress_cases, settings, indices)
        )
    report: dict[str, Any] = json.loads(text)
    report["table"] = table
    report["passed"] = passed
    return report


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m granet campaign fuzz|stress ...``; returns the exit status (2: bad input)."""
    parser = argparse.ArgumentParser(prog="granet campaign",
                                     description="granet fuzz or stress with the cases on Dask")
    parser.add_argument("kind", choices=["fuzz", "stress"])
    parser.add_argument("--cases", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--drop", help="fuzz: the hypothesis to drop")
    parser.add_argument("--out", help="fuzz: write the shrunk counterexamples here")
    parser.add_argument("--scheduler", help="a Dask scheduler's address (default: local)")
    parser.add_argument("--workers", type=int, help="local worker processes")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the summary")
    args = parser.parse_args(argv)
    try:
        if args.kind == "fuzz":
            options = {k: v for k, v in (("drop", args.drop), ("out", args.out)) if v is not None}
            result = fuzz(100 if args.cases is None else args.cases, args.seed,
                          scheduler=args.scheduler, workers=args.workers, **options)
            text = result.pop("summary")
            ok = True
        else:
            result = stress(1000 if args.cases is None else args.cases, args.seed,
                            scheduler=args.scheduler, workers=args.workers)
            text = result.pop("table")
            ok = result.pop("passed")
    except ValueError as e:
        print(f"granet: error: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(json.dumps(result, indent=2) + "\n" if args.json else text)
    return 0 if ok else 1
