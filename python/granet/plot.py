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

__all__ = ["plot", "save"]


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
