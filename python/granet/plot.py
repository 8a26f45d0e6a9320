"""Draw a solved contact network with matplotlib: the force chains.

The picture is decided once, in the core (``granet::plot``), and the command line's SVG
(``--plot net.svg``, ``[outputs] plot``) is the same picture.

matplotlib is imported when a function here is called, not when granet is imported;
:func:`save` writes any image format matplotlib knows (``.png``, ``.pdf``, ``.svg``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from granet import Result

__all__ = ["plot", "plot_path", "plot_steps", "save"]


def plot(
    result: Result,
    ax: Optional[Axes] = None,
    *,
    disks: bool = True,
    arrows: bool = False,
    arrow_scale: Optional[float] = None,
    cmap: str = "viridis",
    colorbar: bool = True,
    linewidths: tuple[float, float] = (0.6, 5.0),
    group_colors: Optional[Sequence[Any]] = None,
    legend: bool = True,
    title: Optional[str] = None,
    clusters: bool = False,
    log: bool = False,
) -> Axes:
    """Draw the contact network of a result: the force chains.

    Solid contacts are solid lines whose width and colour follow the reaction ``mu_e`` (on a
    logarithmic scale with `log`); broken contacts are thin dashed lines; undecided contacts
    dotted; contacts inside one wall plain grey. Disks of each boundary group have their own
    colour, interior disks are grey. The title gives the scene's name, status and counts. The
    core decides all of it (``granet::plot::drawing``): the command line's SVG is the same
    picture.

    Parameters
    ----------
    result : Result
        What :meth:`granet.Scene.solve` returned. Without a solution (status not
        ``"optimal"``) only the network is drawn.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when omitted.
    disks : bool
        Draw the disks.
    arrows : bool
        Draw the displacements as arrows (off by default); the axes reach every arrow's tip.
    arrow_scale : float, optional
        The factor from displacement to arrow length; default: the largest arrow is two mean
        radii long.
    cmap : str
        The colour map of the reactions.
    colorbar : bool
        Add a colour bar of the reactions, with the core's ticks.
    linewidths : (float, float)
        Line widths of the weakest and the strongest solid contact.
    group_colors : sequence of colours, optional
        One colour per boundary group; default: matplotlib's ``tab10`` cycle.
    legend : bool
        Add a legend of the groups and the line styles.
    title : str, optional
        The axes' title; default: the scene's name and status.
    clusters : bool
        Colour each solid contact by its rigid cluster (``tab20``, cycled) instead of its
        reaction, and ring the rattlers in red; needs ``outputs={"rigid_clusters": True}``.
    log : bool
        Colour and widen solid contacts by the logarithm of the reaction, down to four decades
        below the largest, so that a few tiny reactions cannot stretch the scale.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import granet
    >>> result = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02).solve()
    >>> ax = granet.plot(result, arrows=True, log=True)
    >>> ax.get_aspect()
    1.0
    >>> "36 particles" in ax.get_title()
    True
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    if clusters and result.solved and not hasattr(result, "rigid_clusters"):
        raise ValueError("clusters: the result has no rigid clusters "
                         "(solve with outputs={'rigid_clusters': True})")
    names = result.group_names
    if group_colors is not None and len(group_colors) < len(names):
        raise ValueError(f"group_colors: {len(group_colors)} colours for {len(names)} groups")
    # What is drawn is decided by the core (granet::plot), the same picture as the SVG.
    picture = result._core.drawing(
        clusters, arrows, arrow_scale, (float(linewidths[0]), float(linewidths[1])), log
    )
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 8))
    centres, radii, groups = picture["centres"], picture["radii"], result.group_of
    fills: list[Any] = list(picture["fills"])
    if group_colors is not None:
        fills = [group_colors[g] if g >= 0 else f for g, f in zip(groups, fills)]
    if disks:
        circles = [Circle((x, y), r) for (x, y), r in zip(centres, radii)]
        ax.add_collection(PatchCollection(
            circles, facecolors=fills, edgecolors="0.55", linewidths=0.4, alpha=0.45, zorder=1
        ))
    else:
        boundary = groups >= 0
        ax.scatter(centres[boundary, 0], centres[boundary, 1],
                   c=[fills[i] for i in np.flatnonzero(boundary)], s=12, zorder=3)
        ax.scatter(centres[~boundary, 0], centres[~boundary, 1], c="0.5", s=6, zorder=3)

    segments, colours = picture["segments"], np.array(picture["colours"], dtype=object)
    widths, dashes, shades = picture["widths"], np.array(picture["dashes"]), picture["shades"]
    # Solid contacts not coloured by cluster take their colour from `cmap` and the reaction.
    by_cluster = clusters and hasattr(result, "rigid_clusters")
    by_reaction = ~np.isnan(shades) & (not by_cluster)
    chains = None
    for dash, style, zorder in (("dashed", "--", 2), ("dotted", ":", 2), ("solid", "-", 4)):
        chosen = dashes == dash
        plain = chosen & ~by_reaction
        if plain.any():
            ax.add_collection(LineCollection(
                list(segments[plain]), colors=list(colours[plain]), linewidths=widths[plain],
                linestyles=style, capstyle="round", zorder=zorder,
            ))
        if dash == "solid" and (chosen & by_reaction).any():
            # The shades are the core's places on its (linear or log) scale, in [0, 1].
            shaded = chosen & by_reaction
            chains = LineCollection(
                list(segments[shaded]), array=shades[shaded], cmap=cmap,
                norm=Normalize(vmin=0.0, vmax=1.0),
                linewidths=widths[shaded], capstyle="round", zorder=zorder,
            )
            ax.add_collection(chains)
    if len(picture["rattlers"]):
        ring = centres[picture["rattlers"]]
        ax.scatter(ring[:, 0], ring[:, 1], s=60, facecolors="none", edgecolors="tab:red",
                   zorder=6)
    if picture["arrows"] is not None:
        a = picture["arrows"]
        ax.quiver(centres[:, 0], centres[:, 1], a[:, 0], a[:, 1], angles="xy",
                  scale_units="xy", scale=1.0, width=0.003, color="tab:red", zorder=5)
    bar = picture["colour_bar"]
    if colorbar and chains is not None and bar is not None:
        cb = ax.figure.colorbar(chains, ax=ax, shrink=0.75, label=bar["label"])
        cb.set_ticks(list(bar["positions"]), labels=list(bar["labels"]))

    handles: list[Any] = []
    marks = {"line": "-", "dashed": "--", "dotted": ":"}
    for k, (label, colour, mark) in enumerate(picture["legend"]):
        if mark == "disk":
            colour = group_colors[k] if group_colors is not None else colour
            handles.append(Line2D([], [], marker="o", ls="", color=colour, label=label, alpha=0.7))
        elif mark == "ring":
            handles.append(Line2D([], [], marker="o", ls="", mfc="none", color=colour,
                                  label=label))
        elif mark == "arrow":
            handles.append(Line2D([], [], color=colour, marker=r"$\rightarrow$", ls="",
                                  label=label))
        else:
            if label == "solid" and chains is not None:
                colour = plt.get_cmap(cmap)(0.8)
            handles.append(Line2D([], [], color=colour, lw=2.5 if mark == "line" else 0.8,
                                  ls=marks[mark], label=label))

    xmin, xmax, ymin, ymax = picture["bounds"]
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    # The core's title is "name: status · counts"; the counts go on a line of their own.
    ax.set_title(picture["title"].replace(" · ", "\n", 1) if title is None else title,
                 fontsize=10)
    if legend:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.06), fontsize=8,
                  ncol=min(len(handles), 4), frameon=False)
    return ax


def _hull_area(points: Any) -> float:
    """The area of the convex hull of 2D points (Andrew's monotone chain), as the core's."""
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points, dtype=float)})
    if len(pts) < 3:
        return 0.0

    def chain(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    hull = chain(pts) + chain(pts[::-1])
    xs, ys = np.array([h[0] for h in hull]), np.array([h[1] for h in hull])
    return float(0.5 * abs(np.dot(xs, np.roll(ys, -1)) - np.dot(ys, np.roll(xs, -1))))


def plot_path(
    result: Result,
    ax: Optional[Sequence[Axes]] = None,
    *,
    wall: Optional[str] = None,
    strain: Optional[float] = None,
    title: Optional[str] = None,
) -> tuple[Axes, Axes]:
    """Draw the curves of an updated load path: stress against strain, and the dilatancy.

    The left panel is the mean contact stress ``sxx``, ``syy``, ``sxy`` of each step
    (``result.path["stress"]``), or with `wall` the force ``fx``, ``fy`` the contacts exert on
    that boundary group; the right panel is the relative area change ``A / A0 - 1`` of the
    convex hull of the centres, ``A0`` the reference's. Both are against the fraction of the
    wall motion, or with `strain` against ``strain * fraction`` (the strain of the whole
    motion times the fraction reached), starting from the reference at 0.

    Parameters
    ----------
    result : Result
        A result of ``[effects] geometry = "updated"``.
    ax : pair of matplotlib.axes.Axes, optional
        The two panels; a new figure with two side by side when omitted.
    wall : str, optional
        A boundary group whose force is drawn instead of the stress.
    strain : float, optional
        The strain of the whole wall motion; the horizontal axis is then the strain.
    title : str, optional
        The figure's title; default: the scene's name.

    Returns
    -------
    (matplotlib.axes.Axes, matplotlib.axes.Axes)
        The stress (or force) panel and the dilatancy panel.

    Raises
    ------
    NotComputedError
        When the result has no load path (``[effects] geometry = "fixed"``).
    ValueError
        For a `wall` that is not a boundary group, or two axes not given.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import granet
    >>> scene = granet.Scene.hex(6, 6, lift=0.02, effects={"geometry": "updated", "steps": 3})
    >>> stress, dilatancy = granet.plot_path(scene.solve())
    >>> [text.get_text() for text in stress.get_legend().get_texts()]
    ['sxx', 'syy', 'sxy']
    >>> dilatancy.get_xlabel()
    'fraction of the wall motion'
    """
    import matplotlib.pyplot as plt

    path = result.path
    if wall is not None and wall not in path["wall_forces"]:
        raise ValueError(f"wall: {wall!r} is not a boundary group "
                         f"(the groups are {sorted(path['wall_forces'])})")
    if ax is None:
        fig, pair = plt.subplots(1, 2, figsize=(11, 4.5))
        panels = (pair[0], pair[1])
    else:
        if len(ax) != 2:
            raise ValueError(f"ax: {len(ax)} axes given for the two panels")
        panels = (ax[0], ax[1])
    left, right = panels
    scale = 1.0 if strain is None else float(strain)
    x = np.concatenate([[0.0], scale * path["fraction"]])
    xlabel = "fraction of the wall motion" if strain is None else "strain"
    if wall is None:
        s = path["stress"]
        for label, values in (("sxx", s[:, 0, 0]), ("syy", s[:, 1, 1]), ("sxy", s[:, 0, 1])):
            left.plot(x[1:], values, marker="o", ms=3, label=label)
        left.set_ylabel("mean contact stress (tension positive)")
    else:
        f = path["wall_forces"][wall]
        for k, label in enumerate(("fx", "fy")):
            left.plot(x[1:], f[:, k], marker="o", ms=3, label=f"{label} on {wall}")
        left.set_ylabel(f"force of the contacts on {wall}")
    left.axhline(0.0, color="0.7", lw=0.6, zorder=0)
    left.set_xlabel(xlabel)
    left.legend(fontsize=8)
    reference = _hull_area(result.centres)
    dilatancy = path["area"] / reference - 1.0 if reference > 0 else path["area"] * np.nan
    right.plot(x, np.concatenate([[0.0], dilatancy]), marker="o", ms=3, color="tab:purple",
               label="A / A0 - 1")
    right.axhline(0.0, color="0.7", lw=0.6, zorder=0)
    right.set_xlabel(xlabel)
    right.set_ylabel("relative area change")
    right.legend(fontsize=8)
    name = result._meta.get("name")
    heading = title if title is not None else name
    if heading:
        left.figure.suptitle(heading, fontsize=10)
    return left, right


def plot_steps(
    result: Result,
    steps: Optional[Sequence[int]] = None,
    axes: Optional[Sequence[Axes]] = None,
    *,
    disks: bool = True,
    legend: bool = True,
) -> list[Axes]:
    """Draw the contact network at chosen steps of an updated load path, one panel a step.

    Each panel shows the centres after the step and the contacts of the graph it was solved
    on: solid contacts as solid lines, broken ones dashed, undecided ones dotted, contacts
    inside one wall grey; disks of each boundary group in their ``tab10`` colour. The steps
    are those the scene kept with ``[outputs] path_frames`` (the core keeps no other step's
    positions).

    Parameters
    ----------
    result : Result
        A result of ``[effects] geometry = "updated"`` with ``[outputs] path_frames``.
    steps : sequence of int, optional
        The 1-based steps to draw, each one of ``path_frames``; default: all of them.
    axes : sequence of matplotlib.axes.Axes, optional
        One axes a step; a new figure with the panels side by side when omitted.
    disks : bool
        Draw the disks.
    legend : bool
        Add a legend of the line styles to the first panel.

    Returns
    -------
    list of matplotlib.axes.Axes

    Raises
    ------
    NotComputedError
        When the result kept no step (no ``[outputs] path_frames``).
    ValueError
        For a step that was not kept, or as many axes as steps not given.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import granet
    >>> scene = granet.Scene.hex(6, 6, lift=0.02, effects={"geometry": "updated", "steps": 4},
    ...                          outputs={"path_frames": [1, 4]})
    >>> [ax.get_title() for ax in granet.plot_steps(scene.solve())]
    ['step 1 (fraction 0.25)', 'step 4 (fraction 1)']
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    from granet._errors import NotComputedError

    frames = {int(f["step"]): f for f in result._core.path_frames()}
    if not frames:
        raise NotComputedError(
            "path_frames: not kept; set [outputs] path_frames = [steps] along an updated "
            'path ([effects] geometry = "updated")'
        )
    chosen = sorted(frames) if steps is None else [int(k) for k in steps]
    missing = [k for k in chosen if k not in frames]
    if missing:
        raise ValueError(f"steps: {missing} not kept (outputs.path_frames = {sorted(frames)})")
    if axes is None:
        _, grid = plt.subplots(1, len(chosen), figsize=(5 * len(chosen), 5), squeeze=False)
        panels = list(grid[0])
    else:
        panels = list(axes)
        if len(panels) != len(chosen):
            raise ValueError(f"axes: {len(panels)} axes for {len(chosen)} steps")
    groups, radii = result.group_of, result.radii
    palette = plt.get_cmap("tab10")
    fills = ["0.75" if g < 0 else palette(g % 10) for g in groups]
    styles = {"solid": ("-", "0.1", 1.6), "broken": ("--", "tab:orange", 0.8),
              "undecided": (":", "tab:red", 0.8)}
    for ax, k in zip(panels, chosen):
        frame = frames[k]
        centres, edges = frame["centres"], frame["edges"]
        states = np.asarray(frame["states"])
        if disks:
            ax.add_collection(PatchCollection(
                [Circle((x, y), r) for (x, y), r in zip(centres, radii)],
                facecolors=fills, edgecolors="0.55", linewidths=0.4, alpha=0.45, zorder=1,
            ))
        segments = centres[edges] if len(edges) else np.zeros((0, 2, 2))
        for state in ("in_group", "broken", "undecided", "solid"):
            chosen_edges = states == state
            if not chosen_edges.any():
                continue
            style, colour, width = styles.get(state, ("-", "0.6", 0.5))
            ax.add_collection(LineCollection(
                list(segments[chosen_edges]), colors=colour, linewidths=width,
                linestyles=style, zorder=3 if state == "solid" else 2,
            ))
        pad = float(radii.max())
        ax.set_xlim(centres[:, 0].min() - pad, centres[:, 0].max() + pad)
        ax.set_ylim(centres[:, 1].min() - pad, centres[:, 1].max() + pad)
        ax.set_aspect("equal")
        ax.set_title(f"step {k} (fraction {float(frame['fraction']):g})", fontsize=10)
    if legend and panels:
        panels[0].legend(handles=[
            Line2D([], [], ls=style, color=colour, lw=width, label=state)
            for state, (style, colour, width) in styles.items()
        ], fontsize=8, loc="upper right")
    return panels


def save(result: Result, path: str, dpi: int = 150, **options: Any) -> None:
    """Draw `result` with :func:`plot` into an image file (any format matplotlib writes).

    Parameters
    ----------
    result : Result
    path : str
        The file; its extension picks the format (``.png``, ``.svg``, ``.pdf``, ...).
    dpi : int
        Resolution of raster formats.
    **options
        Passed to :func:`plot`.
    """
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 8))
    plot(result, ax, **options)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
