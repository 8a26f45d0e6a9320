"""A sweep on a local Dask cluster against one process solving the same scenes in a loop,
measured in one run.

    python benches/sweep_bench.py [--scenes 1000] [--side 16] [--workers 2] [--json]

The scenes are jittered hex shear boxes of ``side x side`` disks, one per seed. The loop calls
what a worker's task calls for each scene (parse the TOML text, solve, make the row). The sweeps
run on a ``LocalCluster`` of `workers` processes of one thread each, started (and warmed up)
before the clock starts: one task per scene, ten scenes per task, the automatic chunk (about
2048 particles a task), and the automatic chunk writing every row to a Parquet dataset. The per-task overhead is
``(wall seconds x workers - the tasks' own seconds) / tasks``: what the cluster adds to each
task (scheduling, transfer, the client's bookkeeping, sharing the cores with the scheduler and
the client), and is measured again with tasks that do nothing. The cluster's start-up is
printed separately.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from typing import Any

import granet
from granet import sweeps


def nothing(i: int) -> int:
    """A task that does nothing, for the cluster's own per-task cost."""
    return i


def timed_sweep(
    scenes: list[granet.Scene], client: Any, workers: int, **options: Any
) -> dict[str, Any]:
    """One sweep's wall seconds, its tasks' own seconds and the overhead per task."""
    start = time.perf_counter()
    frame = sweeps.sweep(scenes, client=client, **options)
    wall = time.perf_counter() - start
    assert frame["error"].isna().all(), frame["error"].dropna().tolist()[:3]
    tasks = frame.attrs["tasks"]
    busy = float(frame["seconds"].sum())
    return {
        "wall_seconds": wall,
        "task_seconds": busy,
        "tasks": tasks,
        "overhead_per_task_seconds": (wall * workers - busy) / tasks,
        "optimal": int((frame["status"] == "optimal").sum()),
        "peak_rss_bytes": int(frame["peak_rss_bytes"].max()),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=1000)
    parser.add_argument("--side", type=int, default=16, help="disks per row and rows")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    from distributed import Client, LocalCluster, as_completed

    scenes = [
        granet.Scene.hex(args.side, args.side, jitter=0.05, seed=k, shear=0.05, lift=0.05)
        for k in range(args.scenes)
    ]
    texts = [scene.to_toml() for scene in scenes]
    sweeps._solve_text(texts[0])  # warm up: page in the library
    start = time.perf_counter()
    rows = [sweeps._solve_text(text) for text in texts]
    loop = time.perf_counter() - start
    assert all(row["error"] is None for row in rows)

    start = time.perf_counter()
    cluster = LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    client = Client(cluster)
    startup = time.perf_counter() - start
    try:
        warm = [granet.Scene.hex(4, 4, seed=k, lift=0.01) for k in range(4 * args.workers)]
        sweeps.sweep(warm, client=client)  # import granet in every worker
        one = timed_sweep(scenes, client, args.workers, chunk=1)
        ten = timed_sweep(scenes, client, args.workers, chunk=10)
        auto = timed_sweep(scenes, client, args.workers)
        with tempfile.TemporaryDirectory() as folder:
            out = os.path.join(folder, "results.parquet")
            parquet = timed_sweep(scenes, client, args.workers, out=out, flush_seconds=1.0)
        start = time.perf_counter()
        for future in as_completed(client.map(nothing, range(args.scenes), pure=False)):
            future.result()
        trivial = (time.perf_counter() - start) * args.workers / args.scenes
    finally:
        client.close()
        cluster.close()

    report = {
        "scenes": args.scenes,
        "particles": args.side * args.side,
        "workers": args.workers,
        "cores": os.cpu_count(),
        "loop_seconds": loop,
        "cluster_startup_seconds": startup,
        "sweep_chunk_1": one,
        "sweep_chunk_10": ten,
        "sweep_chunk_auto": auto,
        "sweep_chunk_auto_parquet": parquet,
        "trivial_task_overhead_seconds": trivial,
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(
        f"{args.scenes} scenes of N = {args.side * args.side}, {args.workers} workers "
        f"({os.cpu_count()} cores); cluster start-up {startup:.2f} s"
    )
    print(f"{'run':<30}{'tasks':>6}{'wall s':>8}{'speedup':>9}{'task s':>8}{'overhead/task ms':>18}")
    print(f"{'one process, a loop':<30}{'':>6}{loop:8.2f}{1.0:9.2f}{loop:8.2f}{'':>18}")
    for label, r in (
        ("sweep, 1 scene a task", one),
        ("sweep, 10 scenes a task", ten),
        ("sweep, automatic chunk", auto),
        ("sweep, automatic, to Parquet", parquet),
    ):
        print(
            f"{label:<30}{r['tasks']:6d}{r['wall_seconds']:8.2f}{loop / r['wall_seconds']:9.2f}"
            f"{r['task_seconds']:8.2f}{1000 * r['overhead_per_task_seconds']:18.2f}"
        )
    print(f"trivial tasks: {1000 * trivial:.2f} ms a task (wall x workers / tasks)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
