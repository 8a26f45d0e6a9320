"""``python -m granet``: the flags, output and exit status of the Rust binary."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import granet


def granet_py(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "granet", *args], capture_output=True, text=True)


def test_run_default_scene() -> None:
    out = granet_py("run")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("scene      shear-box\n")
    assert "status     optimal" in out.stdout
    def timeless(text: str) -> list[str]:
        return [line for line in text.splitlines() if not line.startswith("stages")]

    assert timeless(out.stdout) == timeless(granet.Scene.default().solve().summary())


def test_run_json_and_out(tmp_path: Path) -> None:
    path = tmp_path / "result.json"
    out = granet_py("run", "--json", "--out", str(path))
    assert out.returncode == 0, out.stderr
    printed = json.loads(out.stdout)
    written = json.loads(path.read_text())
    assert printed["status"] == written["status"] == "optimal"
    assert printed["contacts"] == written["contacts"]
    assert [s["name"] for s in printed["stages"]][0] == "build"


def test_run_scene_file_with_an_svg_plot(tmp_path: Path) -> None:
    scene = tmp_path / "box.toml"
    granet.Scene.hex(6, 6, jitter=0.05, lift=0.02).write(scene)
    out = granet_py("run", str(scene), "--plot", str(tmp_path / "net.svg"))
    assert out.returncode == 0, out.stderr
    svg = (tmp_path / "net.svg").read_text()
    assert svg.lstrip().startswith("<svg") and svg.count("<line") >= 60
    # Other formats are granet.plot.save's: the command line names the field it refused.
    png = granet_py("run", str(scene), "--plot", str(tmp_path / "net.png"))
    assert png.returncode == 2 and "outputs.plot" in png.stderr, png.stderr


def test_help_is_the_binary_parser() -> None:
    out = granet_py("--help")
    assert out.returncode == 0
    for command in ("run", "check", "fuzz", "stress", "bench", "regular-scene"):
        assert command in out.stdout
    assert granet_py("nonsense").returncode == 2


def test_check(tmp_path: Path) -> None:
    scene = tmp_path / "box.toml"
    granet.Scene.hex(5, 5, jitter=0.05, lift=0.01).write(scene)
    out = granet_py("check", str(scene), "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert [s["name"] for s in report["stages"]] == ["build", "checks"]
    assert "displacements" not in report
    assert "a1_feasible" in report["hypotheses"]
    assert "hypotheses" in granet_py("check", str(scene)).stdout


def test_verbose_tells_the_stages_on_stderr(tmp_path: Path) -> None:
    quiet = granet_py("run", "--json")
    assert quiet.returncode == 0, quiet.stderr
    assert quiet.stderr == ""
    stages = [s["name"] for s in json.loads(quiet.stdout)["stages"]]
    loud = granet_py("run", "--json", "-v")
    assert loud.returncode == 0, loud.stderr
    for name in stages:
        assert f"] {name}: done in " in loud.stderr, (name, loud.stderr)
    assert "] interior point: converged" in loud.stderr
    assert "interior point 1:" not in loud.stderr
    assert json.loads(loud.stdout)["contacts"] == json.loads(quiet.stdout)["contacts"]
    assert "] interior point 1: gap " in granet_py("run", "-vv").stderr
    scene = tmp_path / "box.toml"
    granet.Scene.hex(5, 5, jitter=0.05, lift=0.01).write(scene)
    check = granet_py("check", str(scene), "-v")
    assert check.returncode == 0, check.stderr
    assert "] checks: a1_feasible holds in " in check.stderr


def test_the_core_logs_through_python_logging(caplog: pytest.LogCaptureFixture) -> None:
    # Quiet first: the levels the core caches at one call must not hold at the next.
    with caplog.at_level("WARNING", logger="granet"):
        granet.Scene.default().solve()
    assert not [r for r in caplog.records if r.name.startswith("granet")]
    with caplog.at_level("INFO", logger="granet"):
        granet.Scene.default().solve()
    names = {r.name for r in caplog.records}
    assert {"granet.pipeline", "granet.solver.ipm", "granet.solver.driver"} <= names, names
    assert any("interior point: converged" in r.getMessage() for r in caplog.records)
    assert not any(r.levelname == "DEBUG" for r in caplog.records)
    # clarabel's iteration table, which it would print to stdout, comes as DEBUG records.
    caplog.clear()
    with caplog.at_level("DEBUG", logger="granet"):
        result = granet.Scene.default().solve(solver="clarabel")
    assert result.solver.status == "Solved"  # one form: its iterations are the table's
    rows = [r.getMessage() for r in caplog.records if r.getMessage().startswith("clarabel: ")]
    told = {int(row.split()[1]) for row in rows if row.split()[1].isdigit()}
    assert told >= set(range(result.solver.iterations + 1)), rows


def test_default_scene_prints_the_embedded_scene() -> None:
    out = granet_py("default-scene")
    assert out.returncode == 0
    assert out.stdout == granet.DEFAULT_SCENE
    assert granet.Scene.from_toml(out.stdout) == granet.Scene.default()


def test_regular_scene_satisfies_every_hypothesis() -> None:
    out = granet_py("regular-scene", "6", "5", "--seed", "3")
    assert out.returncode == 0, out.stderr
    scene = granet.Scene.from_toml(out.stdout)
    assert all(h.holds for h in scene.check().values())
    assert granet_py("regular-scene", "2", "5").returncode == 2


def test_bad_input_exits_2(tmp_path: Path) -> None:
    scene = tmp_path / "bad.toml"
    scene.write_text("[packing]\nparticles = [[0, 0, 1], [0, 0, 1]]\n")
    out = granet_py("run", str(scene))
    assert out.returncode == 2
    assert out.stderr == "granet: error: particles 0 and 1 have the same centre (0, 0)\n"
    missing = granet_py("check", str(tmp_path / "none.toml"))
    assert missing.stderr.startswith("granet: error: ") and "none.toml" in missing.stderr
    try:
        granet.Scene.from_file(tmp_path / "none.toml")
    except OSError as e:  # the exit status is the core's verdict on the error
        assert missing.returncode == (2 if e.bad_input else 1)  # type: ignore[attr-defined]
    assert granet_py("run", "--plot", str(tmp_path / "x.svg"), "--nonsense").returncode == 2
    assert granet_py().returncode == 2


def test_infeasible_exits_1(tmp_path: Path, infeasible_scene: granet.Scene) -> None:
    path = tmp_path / "squeezed.toml"
    infeasible_scene.write(path)
    out = granet_py("run", str(path), "--json")
    assert out.returncode == 1
    assert json.loads(out.stdout)["status"] == "infeasible"


def test_version() -> None:
    out = granet_py("--version")
    assert out.returncode == 0 and out.stdout.strip() == f"granet {granet.__version__}"


@pytest.mark.skipif("GRANET_BIN" not in os.environ, reason="set GRANET_BIN to the Rust binary")
def test_same_json_as_the_rust_binary(tmp_path: Path) -> None:
    scene = tmp_path / "box.toml"
    granet.Scene.hex(6, 6, jitter=0.05, lift=0.02, outputs={"order_parameter": [1, 2]}).write(scene)
    rust = subprocess.run([os.environ["GRANET_BIN"], "run", str(scene), "--json"],
                          capture_output=True, text=True)
    python = granet_py("run", str(scene), "--json")
    assert rust.returncode == python.returncode == 0
    a, b = json.loads(rust.stdout), json.loads(python.stdout)
    for report in (a, b):
        report.pop("stages")
    assert a == b


def test_progress_shows_the_stages_and_keeps_the_answer(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import granet.progress

    monkeypatch.setattr(granet.progress, "_QUIET_START", 0.0)  # small solves end within a second
    scene = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02)
    plain = scene.solve()
    shown = scene.solve(progress=True)
    err = capsys.readouterr().err
    assert "solve" in err and "interior point" in err, err
    assert np.array_equal(shown.states, plain.states)
    # The logger is as it was: no handler left behind, the level restored.
    logger = logging.getLogger("granet")
    assert logger.level == logging.NOTSET and logger.propagate
    assert not [h for h in logger.handlers if type(h).__name__ == "_StatusLine"]
    # Without the delay lifted a small solve draws nothing.
    monkeypatch.setattr(granet.progress, "_QUIET_START", 60.0)
    scene.solve(progress=True)
    assert "interior point" not in capsys.readouterr().err
