"""Draw a solved contact network with matplotlib: the force chains.

matplotlib is imported when a function here is called, not when granet is imported. From the
command line, ``python -m granet run [SCENE] --plot OUT.png`` solves a scene and draws it.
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
) -> Axes:
    """Draw the contact network of a result: the force chains.

    Solid contacts are solid lines whose width and colour follow the reaction ``mu_e``; broken
    contacts are thin dashed lines; undecided contacts dotted. Disks of each boundary group
    have their own colour, interior disks are grey.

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
        Draw the displacements as arrows.
    arrow_scale : float, optional
        The factor from displacement to arrow length; default: the largest arrow is two mean
        radii long.
    cmap : str
        The colour map of the reactions.
    colorbar : bool
        Add a colour bar of the reactions.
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

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import granet
    >>> result = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02).solve()
    >>> ax = granet.plot(result, arrows=True)
    >>> ax.get_aspect()
    1.0
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 8))
    centres, radii, groups = result.centres, result.radii, result.group_of
    names = result.group_names
    colours = list(group_colors) if group_colors is not None else [
        plt.get_cmap("tab10")(k % 10) for k in range(len(names))
    ]
    if len(colours) < len(names):
        raise ValueError(f"group_colors: {len(colours)} colours for {len(names)} groups")
    handles: list[Any] = []

    if disks:
        faces = [colours[g] if g >= 0 else (0.85, 0.85, 0.85, 1.0) for g in groups]
        circles = [Circle((x, y), r) for (x, y), r in zip(centres, radii)]
        patches = PatchCollection(
            circles, facecolors=faces, edgecolors="0.55", linewidths=0.4, alpha=0.45, zorder=1
        )
        ax.add_collection(patches)
    else:
        boundary = groups >= 0
        ax.scatter(
            centres[boundary, 0],
            centres[boundary, 1],
            c=[colours[g] for g in groups[boundary]],
            s=12,
            zorder=3,
        )
        ax.scatter(centres[~boundary, 0], centres[~boundary, 1], c="0.5", s=6, zorder=3)
    for name, colour in zip(names, colours):
        handles.append(Line2D([], [], marker="o", ls="", color=colour, label=name, alpha=0.7))

    segments = centres[result.edges]
    if not result.solved:
        ax.add_collection(LineCollection(list(segments), colors="0.4", linewidths=0.5, zorder=2))
        handles.append(Line2D([], [], color="0.4", lw=0.5, label="contact (not solved)"))
    else:
        states, mu = result.states, result.reaction
        solid = states == "solid"
        broken = states == "broken"
        undecided = states == "undecided"
        ax.add_collection(
            LineCollection(
                list(segments[broken]), colors="0.35", linewidths=0.6, linestyles="--", zorder=2
            )
        )
        handles.append(Line2D([], [], color="0.35", lw=0.6, ls="--", label="broken"))
        if undecided.any():
            ax.add_collection(
                LineCollection(
                    list(segments[undecided]), colors="tab:red", linewidths=0.8, linestyles=":",
                    zorder=2,
                )
            )
            handles.append(Line2D([], [], color="tab:red", lw=0.8, ls=":", label="undecided"))
        strength = mu[solid]
        top = float(strength.max()) if strength.size else 0.0
        norm = Normalize(vmin=0.0, vmax=top if top > 0 else 1.0)
        lo, hi = linewidths
        widths = lo + (hi - lo) * (strength / top if top > 0 else np.zeros_like(strength))
        rc = result.rigid_clusters if clusters else None
        if clusters and rc is None:
            raise ValueError("clusters: the result has no rigid clusters "
                             "(solve with outputs={'rigid_clusters': True})")
        if rc is not None:
            palette = plt.get_cmap("tab20")
            ids = rc.contact_cluster[solid]
            colours_of = [palette(int(c) % 20) if c >= 0 else (0.0, 0.0, 0.0, 1.0) for c in ids]
            chains = LineCollection(list(segments[solid]), colors=colours_of, linewidths=widths,
                                    capstyle="round", zorder=4)
            ax.add_collection(chains)
            handles.append(Line2D([], [], color=palette(0), lw=2.5,
                                  label=f"solid, {len(rc.clusters)} rigid clusters"))
            if len(rc.rattlers):
                ax.scatter(centres[rc.rattlers, 0], centres[rc.rattlers, 1],
                           s=60, facecolors="none", edgecolors="tab:red", zorder=6)
                handles.append(Line2D([], [], marker="o", ls="", mfc="none", color="tab:red",
                                      label="rattler"))
        else:
            chains = LineCollection(
                list(segments[solid]), array=strength, cmap=cmap, norm=norm, linewidths=widths,
                capstyle="round", zorder=4,
            )
            ax.add_collection(chains)
            handles.append(Line2D([], [], color=plt.get_cmap(cmap)(0.8), lw=2.5, label="solid"))
        if colorbar and rc is None:
            ax.figure.colorbar(chains, ax=ax, shrink=0.75, label=r"reaction $\mu_e$ (energy units)")

    if arrows and result.solved:
        u = result.displacements
        largest = float(np.linalg.norm(u, axis=1).max())
        scale = arrow_scale
        if scale is None:
            scale = 2.0 * float(radii.mean()) / largest if largest > 0 else 1.0
        ax.quiver(
            centres[:, 0], centres[:, 1], scale * u[:, 0], scale * u[:, 1],
            angles="xy", scale_units="xy", scale=1.0, width=0.003, color="tab:red", zorder=5,
        )
        handles.append(
            Line2D([], [], color="tab:red", marker=r"$\rightarrow$", ls="",
                   label=f"displacement x {scale:.3g}")
        )

    pad = float(radii.max())
    ax.set_xlim(centres[:, 0].min() - pad, centres[:, 0].max() + pad)
    ax.set_ylim(centres[:, 1].min() - pad, centres[:, 1].max() + pad)
    ax.set_aspect("equal")
    if title is None:
        scene_name = result.scene.name
        title = f"{scene_name}: {result.status}" if scene_name else result.status
    ax.set_title(title)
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
