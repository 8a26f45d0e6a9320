"""granet.plot draws force chains into a non-empty PNG (Agg backend)."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest

import granet
from granet.plot import save


def assert_image(path: Path) -> None:
    assert path.stat().st_size > 10_000
    pixels = matplotlib.image.imread(path)
    assert pixels.ndim == 3 and pixels.shape[0] > 200 and pixels.shape[1] > 200
    assert pixels[..., :3].std() > 0.05, "the image is blank"


def test_plot_to_png(tmp_path: Path, default_result: granet.Result) -> None:
    fig, ax = plt.subplots()
    out = granet.plot(default_result, ax, arrows=True)
    assert out is ax
    solid = int(default_result.solid.sum())
    widths = [c for c in ax.collections if len(c.get_segments() if hasattr(c, "get_segments") else []) == solid]
    assert widths, "no line collection with one segment per solid contact"
    chain = widths[0].get_linewidths()
    reaction = default_result.reaction[default_result.solid]
    # line width follows the reaction: the strongest contact gets the widest line
    assert chain[int(np.argmax(reaction))] == pytest.approx(max(chain))
    path = tmp_path / "force-chains.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    assert_image(path)


@pytest.mark.parametrize("options", [{"disks": False}, {"colorbar": False, "legend": False},
                                     {"group_colors": ["k", "r", "g", "b"], "title": "box"}])
def test_plot_options(tmp_path: Path, default_result: granet.Result, options: dict) -> None:
    path = tmp_path / "plot.png"
    save(default_result, str(path), **options)
    assert_image(path)


def test_plot_without_a_solution(tmp_path: Path, infeasible_scene: granet.Scene) -> None:
    result = infeasible_scene.solve()
    ax = granet.plot(result)
    assert ax.get_title() == "infeasible"
    path = tmp_path / "infeasible.png"
    ax.figure.savefig(path)
    plt.close(ax.figure)
    assert path.stat().st_size > 1000


def test_too_few_group_colours(default_result: granet.Result) -> None:
    with pytest.raises(ValueError, match="group_colors: 1 colours for 4 groups"):
        granet.plot(default_result, group_colors=["k"])
    plt.close("all")


def test_matplotlib_is_imported_lazily() -> None:
    import subprocess

    code = "import granet, sys; granet.Scene.default().solve(); print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
