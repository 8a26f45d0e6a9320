"""Parameter sweeps on Dask (granet.sweeps, docs/sweeps.md): the rows match single solves, a
worker that dies or a cluster restarted mid-sweep loses no scene, a rerun into the same Parquet
dataset solves nothing again, a bad scene is a row, and the shell command's exit status."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any, Iterator

import numpy as np

import pytest

import granet

pytest.importorskip("distributed")
pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

from granet.sweeps import GridError, main, sweep  # noqa: E402


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, Client(cluster) as c:
        yield c


def small_scenes(count: int = 20) -> list[granet.Scene]:
    return [
        granet.Scene.hex(5, 5, jitter=0.1, seed=k, lift=0.01, shear=0.005) for k in range(count)
    ]


def assert_rows_match_single_solves(frame: Any, scenes: list[granet.Scene]) -> None:
    assert len(frame) == len(scenes)
    for row, scene in zip(frame.itertuples(), scenes):
        result = scene.solve()
        assert row.error is None
        assert row.status == result.status
        counts = result.counts
        assert counts is not None
        assert (row.solid, row.broken, row.undecided) == (
            counts.solid,
            counts.broken,
            counts.undecided,
        )
        assert row.contacts == len(result.edges)
        assert result.theorem is not None and bool(row.theorem) == result.theorem.holds
        assert bool(row.verified) == result.solver.certificate.verified


def test_sweep_matches_single_runs(client: Any) -> None:
    scenes = small_scenes()
    frame = sweep(scenes, client=client)
    assert_rows_match_single_solves(frame, scenes)
    assert frame.attrs["ran"] == 20 and frame.attrs["skipped"] == 0
    assert frame["key"].is_unique
    assert (frame["peak_rss_bytes"] > 0).all()
    assert frame["seconds"].notna().all()


def test_grid_gives_one_column_per_key_and_every_combination(client: Any) -> None:
    base = granet.Scene.hex(5, 5, jitter=0.1, lift=0.01)
    grid = {"model.d": [1e3, 1e4], "packing.generator.seed": [0, 1, 2]}
    frame = sweep(grid, base=base, client=client)
    assert list(frame.columns[:2]) == ["model.d", "packing.generator.seed"]
    assert list(zip(frame["model.d"], frame["packing.generator.seed"])) == [
        (d, s) for d in (1e3, 1e4) for s in (0, 1, 2)
    ]
    scenes = [
        granet.Scene.hex(5, 5, jitter=0.1, seed=s, lift=0.01, d=d)
        for d in (1e3, 1e4)
        for s in (0, 1, 2)
    ]
    assert_rows_match_single_solves(frame, scenes)


needs_sigkill = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="no SIGKILL here")


@needs_sigkill
def test_a_killed_worker_loses_nothing(client: Any) -> None:
    scenes = [granet.Scene.hex(30, 30, jitter=0.05, seed=k, lift=0.02) for k in range(12)]
    before = set(client.run(os.getpid).values())
    killed: list[int] = []

    def kill_a_worker(done: int, total: int) -> None:
        if not killed:  # after the first scene, with the others queued or running
            killed.append(sorted(before)[0])
            os.kill(killed[0], signal.SIGKILL)

    frame = sweep(scenes, client=client, progress=kill_a_worker)
    client.wait_for_workers(2)
    assert killed and killed[0] not in set(client.run(os.getpid).values())
    assert frame["error"].isna().all()
    assert_rows_match_single_solves(frame, scenes)


@needs_sigkill
def test_a_scene_whose_worker_dies_too_often_is_lost_and_runs_again(
    client: Any, tmp_path: Path
) -> None:
    scenes = [granet.Scene.hex(30, 30, jitter=0.05, seed=k, lift=0.02) for k in range(12)]
    scheduler = client.cluster.scheduler
    allowed = scheduler.allowed_failures
    scheduler.allowed_failures = 0  # the first death of a worker fails its tasks
    pids = sorted(client.run(os.getpid).values())
    killed: list[int] = []

    def kill_a_worker(done: int, total: int) -> None:
        if not killed:
            killed.append(pids[0])
            os.kill(pids[0], signal.SIGKILL)

    out = tmp_path / "results.parquet"
    try:
        frame = sweep(scenes, client=client, out=out, progress=kill_a_worker)
    finally:
        scheduler.allowed_failures = allowed
    client.wait_for_workers(2)
    lost = frame["status"] == "lost"
    assert set(frame["status"]) <= {"optimal", "lost"}
    assert frame["error"][lost].str.startswith("KilledWorker").all()
    again = sweep(scenes, client=client, out=out)
    assert again.attrs["ran"] == int(lost.sum()) and again.attrs["skipped"] == 12 - lost.sum()
    assert_rows_match_single_solves(again, scenes)


def test_a_restart_mid_sweep_loses_nothing(client: Any) -> None:
    scenes = [granet.Scene.hex(24, 24, jitter=0.05, seed=k, lift=0.02) for k in range(10)]
    restarted: list[bool] = []

    def restart(done: int, total: int) -> None:
        if not restarted:
            restarted.append(True)
            client.restart()  # releases every task of the cluster

    frame = sweep(scenes, client=client, progress=restart)
    assert restarted
    assert_rows_match_single_solves(frame, scenes)


def test_rerun_into_the_same_parquet_skips_finished_scenes(client: Any, tmp_path: Path) -> None:
    out = tmp_path / "results.parquet"
    base = granet.Scene.hex(5, 5, jitter=0.1, lift=0.01)
    grid = {"packing.generator.seed": list(range(6)), "model.d": [1e4, -1.0]}
    first = sweep(grid, base=base, client=client, out=out)
    assert first.attrs["ran"] == 6 and first.attrs["skipped"] == 0
    assert (first["status"] == "error").sum() == 6  # d = -1 fails before any worker runs
    second = sweep(grid, base=base, client=client, out=out)
    assert second.attrs["ran"] == 0 and second.attrs["skipped"] == 12
    columns = ["packing.generator.seed", "model.d", "key", "status", "solid", "broken", "error"]
    pd.testing.assert_frame_equal(first[columns], second[columns])
    # a larger grid solves only what is new
    grid["packing.generator.seed"] = list(range(8))
    third = sweep(grid, base=base, client=client, out=out)
    assert third.attrs["ran"] == 2 and third.attrs["skipped"] == 12
    stored = pd.read_parquet(out)
    assert len(stored) == 16 and stored["key"].is_unique


def test_lost_rows_run_again(client: Any, tmp_path: Path) -> None:
    import pyarrow as pa  # type: ignore[import-untyped,unused-ignore]
    import pyarrow.parquet as pq  # type: ignore[import-untyped,unused-ignore]

    out = tmp_path / "results.parquet"
    scenes = small_scenes(3)
    first = sweep(scenes, client=client, out=out)
    stored = pd.read_parquet(out)
    lost = stored[stored["key"] != first["key"][0]].copy()
    lost["status"], lost["error"] = "lost", "KilledWorker: the worker died"
    pq.write_table(pa.Table.from_pandas(lost, preserve_index=False), out / "part-999999-x.parquet")
    again = sweep(scenes, client=client, out=out)
    assert again.attrs["ran"] == 0  # a finished row outweighs a lost one of the same scene
    for part in out.iterdir():
        part.unlink()
    pq.write_table(pa.Table.from_pandas(lost, preserve_index=False), out / "part-000000-x.parquet")
    again = sweep(scenes, client=client, out=out)
    assert again.attrs["ran"] == 3 and again.attrs["skipped"] == 0
    assert again["status"].tolist() == ["optimal"] * 3
    assert pd.read_parquet(out)["status"].tolist() == ["optimal"] * 3


def test_bad_scenes_are_rows_not_crashes(client: Any, tmp_path: Path) -> None:
    good = tmp_path / "good.toml"
    granet.Scene.hex(5, 5, jitter=0.1, lift=0.01).write(good)
    broken = tmp_path / "broken.toml"
    broken.write_text("[packing]\nparticles = 3\n")
    missing = tmp_path / "missing.toml"
    walls = granet.Scene.hex(5, 5, shear=0.3)  # the walls interpenetrate: found by the worker
    frame = sweep([str(good), str(broken), missing, walls, {"colour": "red"}], client=client)
    assert frame["status"].tolist() == ["optimal", "error", "error", "error", "error"]
    assert frame["error"][0] is None
    assert frame["error"][1].startswith("ParseError") and "particles" in frame["error"][1]
    assert "missing.toml" in frame["error"][2]
    assert frame["error"][3].startswith("InterpenetrationError") and frame["worker"][3]
    assert "colour" in frame["error"][4]
    assert frame["path"].tolist()[:3] == [str(good), str(broken), str(missing)]


def test_bad_grids_raise_naming_the_field() -> None:
    with pytest.raises(GridError, match=r"vary\.model\.d: expected a list"):
        sweep({"model.d": 1e4})
    with pytest.raises(GridError, match=r"vary\.model\.d: an empty list"):
        sweep({"model.d": []})
    with pytest.raises(GridError, match=r"vary\.groups\.9\.translate: groups has 4 entries"):
        sweep({"groups.9.translate": [[0.0, 0.1]]}, base=granet.Scene.hex(4, 4))
    with pytest.raises(GridError, match=r"grid: unknown key `bsae`"):
        sweep({"bsae": "x.toml", "vary": {"model.d": [1.0]}})
    with pytest.raises(GridError, match=r"scenes\[1\]: expected a scene file path"):
        sweep([granet.Scene.default(), 3])  # type: ignore[list-item]


def grid_file(folder: Path, seeds: list[int]) -> Path:
    granet.Scene.hex(5, 5, jitter=0.1, lift=0.01).write(folder / "box.toml")
    path = folder / "grid.toml"
    path.write_text(
        'base = "box.toml"\n[vary]\n"model.d" = [1e3, 1e4]\n'
        f"packing.generator.seed = {seeds}\n"
    )
    return path


def test_cli_runs_a_grid_file_and_resumes(
    client: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results.parquet"
    grid = grid_file(tmp_path, [0, 1])
    assert main([str(grid), "--out", str(out), "--workers", "2", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("scenes     4 (4 solved, 0 already in the results)\n")
    assert "status     4 optimal" in printed
    grid = grid_file(tmp_path, [0, 1, 2])
    address = client.scheduler.address
    assert main(["sweep", str(grid), "--out", str(out), "--scheduler", address, "--quiet"]) == 0
    assert "(2 solved, 4 already in the results)" in capsys.readouterr().out
    stored = pd.read_parquet(out)
    assert sorted(zip(stored["model.d"], stored["packing.generator.seed"])) == [
        (d, s) for d in (1e3, 1e4) for s in (0, 1, 2)
    ]


def test_inline_base_table(client: Any, tmp_path: Path) -> None:
    path = tmp_path / "grid.toml"
    path.write_text(
        "[base.packing]\n"
        'generator = { kind = "hex", nx = 4, ny = 4, radius = 0.5, jitter = 0.1 }\n'
        '[[base.groups]]\nside = "bottom"\n'
        '[[base.groups]]\nside = "top"\ntranslate = [0.0, 0.01]\n'
        "[vary]\n\"packing.generator.seed\" = [3, 4]\n"
    )
    frame = sweep(path, client=client)
    assert frame["status"].tolist() == ["optimal", "optimal"]
    assert frame["particles"].tolist() == [16, 16]


def test_the_example_grid(client: Any) -> None:
    grid = Path(__file__).resolve().parents[2] / "examples" / "sweep-grid.toml"
    frame = sweep(grid, client=client, chunk=5)
    assert len(frame) == 20 and frame.attrs["ran"] == 20
    assert (frame["status"] == "optimal").all() and frame["verified"].all()
    assert set(frame["name"]) == {"shear-box-16"}


@pytest.mark.parametrize(
    "text, field",
    [
        ('base = "box.toml"\n', "vary"),
        ('base = "nowhere.toml"\n[vary]\n"model.d" = [1.0]\n', "base: cannot read nowhere.toml"),
        ('[vary]\n"model.d" = 5\n', "vary.model.d"),
        ('[base]\nname = 3\n[vary]\n"model.d" = [1.0]\n', "base: "),
        ("[vary\n", "not a grid file"),
        ('[vary]\n"model.d" = [1.0]\n[sweep]\nworkers = 2\n', "unknown key `sweep`"),
    ],
)
def test_cli_bad_grid_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, field: str
) -> None:
    granet.Scene.hex(4, 4).write(tmp_path / "box.toml")
    grid = tmp_path / "grid.toml"
    grid.write_text(text)
    assert main([str(grid), "--workers", "1"]) == 2
    error = capsys.readouterr().err
    assert error.startswith("granet sweep: error: ") and field in error


def test_cli_usage_errors_exit_2(tmp_path: Path) -> None:
    assert main([]) == 2
    assert main([str(tmp_path / "missing.toml")]) == 2
    grid = grid_file(tmp_path, [0])
    assert main([str(grid), "--workers", "0"]) == 2
    assert main([str(grid), "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert main([str(grid), "--scheduler", "nonsense://host"]) == 2


def test_without_dask_the_error_says_how_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=r"pip install granet\[dask\]"):
        sweep([granet.Scene.default()])


def test_importing_the_module_imports_no_dask_or_pandas() -> None:
    code = (
        "import sys, granet.sweeps; "
        "assert not {'dask', 'distributed', 'pandas', 'pyarrow'} & set(sys.modules), sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def mean_reaction(result: granet.Result) -> dict[str, Any]:
    """A column of the user's: defined at module level, pickled to the workers by reference."""
    if not result.solved:
        return {"mean_reaction": None, "tag": "none"}
    return {"mean_reaction": float(result.reaction.mean()), "tag": f"n{len(result.radii)}"}


def test_extra_columns_match_the_results(client: Any) -> None:
    scenes = small_scenes(4)
    frame = sweep(scenes, client=client, rigid_clusters=True, percolates=("bottom", "top"),
                  order_parameter=[1, 2], add_columns=mean_reaction)
    assert list(frame.columns[-9:]) == [
        "rigid_clusters", "largest_cluster", "rattlers", "floppy_modes", "percolates",
        "order_parameter_1", "order_parameter_2", "mean_reaction", "tag",
    ]
    assert "added_columns" not in frame.columns
    for row, scene in zip(frame.itertuples(), scenes):
        data = scene.to_dict()
        data["outputs"].update(rigid_clusters=True, percolates=["bottom", "top"])
        result = granet.Scene.from_dict(data).solve()
        rc = result.rigid_clusters
        assert row.error is None
        assert row.rigid_clusters == len(rc.clusters)
        assert row.largest_cluster == len(rc.clusters[0].particles)
        assert row.rattlers == len(rc.rattlers)
        assert row.floppy_modes == rc.floppy_modes.generic
        assert rc.percolates is not None and bool(row.percolates) == rc.percolates.holds
        for k in (1, 2):
            rho = result.order_parameter(k)
            assert getattr(row, f"order_parameter_{k}") == pytest.approx(np.nanmean(rho))
        assert row.mean_reaction == pytest.approx(result.reaction.mean())
        assert row.tag == "n25"
    assert str(frame.rigid_clusters.dtype) == "Int64" and str(frame.percolates.dtype) == "boolean"


def test_a_failing_user_function_keeps_the_solve(client: Any) -> None:
    def broken(result: granet.Result) -> dict[str, Any]:
        return {"status": 1}  # a column of the sweep's own

    frame = sweep(small_scenes(2), client=client, add_columns=broken)
    assert list(frame.status) == ["optimal", "optimal"]
    assert all("add_columns: ValueError: the column 'status'" in e for e in frame.error)
    with pytest.raises(GridError, match="add_columns: 3 is not callable"):
        sweep(small_scenes(1), client=client, add_columns=3)  # type: ignore[arg-type]
    with pytest.raises(GridError, match="percolates: 'bottom' is not two group names"):
        sweep(small_scenes(1), client=client, percolates="bottom")  # type: ignore[arg-type]
    with pytest.raises(GridError, match="order_parameter: -1 is not a non-negative integer"):
        sweep(small_scenes(1), client=client, order_parameter=[-1])


def test_the_parquet_is_in_input_order_also_after_a_resume(client: Any, tmp_path: Path) -> None:
    out = tmp_path / "results.parquet"
    # large scenes first, so that the small ones finish first
    sides = [14, 12, 10, 4, 3, 5, 4]
    scenes = [granet.Scene.hex(n, n, jitter=0.05, seed=k, lift=0.01)
              for k, n in enumerate(sides)]
    first = sweep(scenes[::2], client=client, out=out, chunk=1)
    stored = pd.read_parquet(out)
    assert list(stored.key) == list(first.key)
    frame = sweep(scenes, client=client, out=out, chunk=1)
    assert frame.attrs["skipped"] == len(scenes[::2])
    assert list(frame.particles) == [n * n for n in sides]
    stored = pd.read_parquet(out)
    assert list(stored.key) == list(frame.key)
    # asking for a column the stored rows lack solves them again, in order
    again = sweep(scenes, client=client, out=out, rigid_clusters=True, add_columns=mean_reaction)
    assert again.attrs["ran"] == len(scenes) and again.rigid_clusters.notna().all()
    stored = pd.read_parquet(out)
    assert list(stored.key) == list(frame.key) and stored.mean_reaction.notna().all()
    resumed = sweep(scenes, client=client, out=out, rigid_clusters=True,
                    add_columns=mean_reaction)
    assert resumed.attrs["ran"] == 0
    pd.testing.assert_frame_equal(
        resumed[["key", "rigid_clusters", "mean_reaction", "tag"]],
        again[["key", "rigid_clusters", "mean_reaction", "tag"]],
    )


def test_a_script_without_the_main_guard_is_told_what_to_add(tmp_path: Path) -> None:
    script = tmp_path / "unguarded.py"
    script.write_text(
        "import granet\n"
        "frame = granet.sweep([granet.Scene.hex(4, 4, lift=0.01)], workers=1)\n"
    )
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode != 0
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("granet.sweeps.GridError: ") and str(script) in last
    assert 'if __name__ == "__main__":' in last
    assert "bootstrapping" not in done.stderr


def test_a_spawned_process_importing_an_unguarded_script_gets_the_same_error(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import multiprocessing

    from granet import sweeps

    monkeypatch.setattr(multiprocessing.current_process(), "_inheriting", True, raising=False)
    with pytest.raises(GridError, match='if __name__ == "__main__":'):
        sweeps._check_main_guard()


def test_sweep_is_in_the_help_and_typed() -> None:
    import inspect

    done = subprocess.run([sys.executable, "-m", "granet", "--help"], capture_output=True,
                          text=True, check=True)
    commands = done.stdout.split("Commands of python -m granet:")[1]
    assert "sweep" in commands and "campaign" in commands
    assert granet.sweep is sweep
    parameters = inspect.signature(granet.sweep).parameters
    assert {"scenes_or_grid", "client", "out", "rigid_clusters", "add_columns"} <= set(parameters)
    assert not any(p.kind is p.VAR_KEYWORD for p in parameters.values())
