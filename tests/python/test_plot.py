"""granet.plot draws force chains into a non-empty PNG (Agg backend): the core's picture with
its legend, colour bar, counted title, arrows only when asked, on a linear or log scale."""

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
    # Contacts inside one wall are drawn plain: the chains are the other solid contacts.
    g, (i, j) = default_result.group_of, default_result.edges.T
    chained = default_result.solid & ~((g[i] >= 0) & (g[i] == g[j]))
    solid = int(chained.sum())
    widths = [c for c in ax.collections if len(c.get_segments() if hasattr(c, "get_segments") else []) == solid]
    assert widths, "no line collection with one segment per solid contact"
    chain = widths[0].get_linewidths()
    reaction = default_result.reaction[chained]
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
    assert ax.get_title().startswith("infeasible\n")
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


def test_arrows_only_when_asked_and_inside_the_axes(default_result: granet.Result) -> None:
    from matplotlib.quiver import Quiver

    ax = granet.plot(default_result)
    assert not [c for c in ax.collections if isinstance(c, Quiver)]
    plt.close("all")
    ax = granet.plot(default_result, arrows=True, arrow_scale=2e3)
    (quiver,) = [c for c in ax.collections if isinstance(c, Quiver)]
    tips = default_result.centres + 2e3 * default_result.displacements
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert ((tips[:, 0] >= x0) & (tips[:, 0] <= x1) & (tips[:, 1] >= y0) & (tips[:, 1] <= y1)).all()
    assert quiver.N == len(tips)
    plt.close("all")


def test_legend_title_and_colour_bar_come_from_the_core(default_result: granet.Result) -> None:
    fig, ax = plt.subplots()
    granet.plot(default_result, ax, log=True)
    legend = ax.get_legend()
    assert legend is not None
    labels = [t.get_text() for t in legend.get_texts()]
    assert {"solid", "broken", "wall contact", "bottom", "top"} <= set(labels)
    c = default_result.counts
    assert c is not None
    assert ax.get_title() == (
        f"shear-box: optimal\n{len(default_result.radii)} particles, "
        f"{len(default_result.edges)} contacts: {c.solid} solid, {c.broken} broken, "
        f"{c.in_group} within a wall"
    )
    picture = default_result._core.drawing(True, False, None, (0.6, 5.0), True)
    bar = picture["colour_bar"]
    assert bar["log"] and bar["label"] == "reaction μ (log)"
    (cbar,) = [a for a in fig.axes if a is not ax]
    ticks = [t.get_text() for t in cbar.get_yticklabels()]
    assert ticks == list(bar["labels"])
    np.testing.assert_allclose(cbar.get_yticks(), bar["positions"])
    plt.close(fig)


def test_a_log_scale_spreads_the_shades(default_result: granet.Result) -> None:
    linear = default_result._core.drawing(False, False, None, (0.6, 5.0), False)
    log = default_result._core.drawing(False, False, None, (0.6, 5.0), True)
    chained = ~np.isnan(linear["shades"])
    assert (chained == ~np.isnan(log["shades"])).all() and chained.any()
    bar, r = log["colour_bar"], default_result.reaction[chained]
    assert bar["high"] == r.max() and bar["low"] >= bar["high"] * 1e-4
    with np.errstate(divide="ignore"):
        want = np.clip(np.log(r / bar["low"]) / np.log(bar["high"] / bar["low"]), 0.0, 1.0)
    np.testing.assert_allclose(log["shades"][chained], want, atol=1e-12)
    np.testing.assert_allclose(linear["shades"][chained], r / r.max(), atol=1e-12)
    # Small reactions rise on the log scale.
    assert np.median(log["shades"][chained]) > np.median(linear["shades"][chained])


def test_the_command_line_draws_arrows_and_a_log_scale(tmp_path: Path) -> None:
    import subprocess

    svg = tmp_path / "net.svg"
    plain = tmp_path / "plain.svg"
    for path, flags in ((svg, ["--arrows", "--log-force"]), (plain, [])):
        done = subprocess.run([sys.executable, "-m", "granet", "run", "--plot", str(path), *flags],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    text, plain_text = svg.read_text(), plain.read_text()
    assert ">reaction μ</text>" in text and ">(log)</text>" in text and "<path" in text and "displacement ×" in text
    assert "(log)" not in plain_text and "displacement ×" not in plain_text
    assert ">wall contact</text>" in plain_text
    done = subprocess.run([sys.executable, "-m", "granet", "run", "--arrows"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "--plot" in done.stderr
