"""Parameter sweeps: many scenes solved on a Dask cluster, one row of results per scene.

:func:`sweep` takes scene files, :class:`granet.Scene` objects, scene dicts or a parameter grid
(a base scene and the values of dotted keys to vary), solves each scene in a worker process of a
``dask.distributed`` cluster (a :class:`~distributed.LocalCluster` on this machine unless a
client or a scheduler address is given) and returns a :class:`pandas.DataFrame`. With ``out``
the rows go to a Parquet dataset as they arrive, and a rerun into it solves only what is not
there yet. :func:`main` is the shell command ``python -m granet sweep GRID.toml``.

Workers receive the scene's TOML text and return plain rows; the scene is parsed and solved in
the worker. A scene that fails becomes a row with its ``error``; a worker that dies has its
scenes run again elsewhere. dask, pandas and pyarrow are imported only here, inside the
functions (``pip install granet[dask]``). docs/sweeps.md has the grid format, the columns and the
benchmark.

Examples
--------
>>> from granet.sweeps import sweep
>>> grid = {"base": granet.Scene.hex(8, 8, lift=0.02), "vary": {"packing.generator.seed": [0, 1]}}
>>> frame = sweep(grid, workers=2)  # doctest: +SKIP
>>> frame[["packing.generator.seed", "status", "solid", "broken"]]  # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import hashlib
import itertools
import json
import logging
import os
import socket
import sys
import time
import uuid
import warnings
from typing import TYPE_CHECKING, Any, Callable, Iterator, Mapping, Optional, Sequence, Union

import granet

if TYPE_CHECKING:  # pragma: no cover
    import pandas  # type: ignore[import-untyped,unused-ignore]

__all__ = ["COLUMNS", "EXTRA_COLUMNS", "GridError", "main", "read_grid", "summary", "sweep"]

INSTALL_HINT = "pip install granet[dask]"

SceneInput = Union[str, "os.PathLike[str]", granet.Scene, Mapping[str, Any]]
Progress = Union[bool, Callable[[int, int], None]]

COLUMNS: dict[str, str] = {
    "name": "the scene's name (None when it has none)",
    "path": "the scene file, for scenes given as files",
    "key": "a hash of the scene as granet writes it: the row's identity in `out`",
    "status": "optimal, infeasible, solver_failed; error (the scene failed); lost (its worker "
    "died too often, or the cluster failed it)",
    "message": "why the status is not optimal",
    "particles": "particles",
    "interior": "interior particles",
    "contacts": "contacts",
    "solid": "solid contacts",
    "broken": "broken contacts",
    "undecided": "undecided contacts (an uncertified answer)",
    "theorem": "whether Theorem 5.1 holds (None when undecided contacts leave it open)",
    "verified": "whether the answer is certified",
    "epsilon": "the certificate's relative perturbation",
    "solver": "the solver that gave the answer",
    "energy": "the energy Q of the minimizer",
    "warnings": "the result's warnings, one a line",
    "seconds": "wall seconds of the task in the worker: parse, solve and the row",
    "peak_rss_bytes": "the worker process's peak resident memory when the scene was done",
    "peak_rss_growth_bytes": "how much this scene raised that peak",
    "worker": "host:pid of the worker process",
    "error": "why the scene failed (None when it did not)",
}
"""The columns of a sweep's DataFrame after the varied keys, each with what it holds."""

_KINDS: dict[str, str] = {
    "particles": "int",
    "interior": "int",
    "contacts": "int",
    "solid": "int",
    "broken": "int",
    "undecided": "int",
    "theorem": "bool",
    "verified": "bool",
    "epsilon": "float",
    "energy": "float",
    "seconds": "float",
    "peak_rss_bytes": "int",
    "peak_rss_growth_bytes": "int",
}
"""The value kind of each fixed column that is not a string."""

EXTRA_COLUMNS: dict[str, str] = {
    "rigid_clusters": "rigid clusters of the solid network (`rigid_clusters=True`)",
    "largest_cluster": "particles of the largest rigid cluster",
    "rattlers": "rattlers: interior disks held by no two non-collinear solid contacts",
    "floppy_modes": "floppy modes of the solid network (the pebble game's count)",
    "percolates": "whether one rigid cluster joins the two groups of `percolates=(a, b)`",
    "order_parameter_K": "for each K of `order_parameter=[K, ...]`: the mean of the order "
    "parameter rho(i, K) over the particles whose ball holds an edge",
}
"""The columns a sweep adds on request, after :data:`COLUMNS`, each with what it holds."""

_KINDS.update(
    rigid_clusters="int", largest_cluster="int", rattlers="int", floppy_modes="int",
    percolates="bool",
)

ADDED = "added_columns"
"""The Parquet column that lists, per row, the columns `add_columns` gave it (JSON)."""

GUARD_MESSAGE = (
    "this script starts a local Dask cluster when it is imported: its worker processes import "
    "the script again and would start another. Put the sweep under "
    '`if __name__ == "__main__":` (docs/sweeps.md), or pass client= or scheduler='
)

_GRID_KEYS = ("base", "vary")


class GridError(granet.SceneError):
    """A sweep's input that cannot be expanded into scenes (a bad grid, a bad option); the
    message names the field. A ``ValueError``, as every bad input of granet."""


def _require() -> None:
    """Import what a sweep needs, or say how to install it."""
    try:
        import distributed  # type: ignore[import-untyped,unused-ignore]  # noqa: F401
        import pandas  # type: ignore[import-untyped,unused-ignore]  # noqa: F401
        import pyarrow  # type: ignore[import-untyped,unused-ignore]  # noqa: F401
    except ImportError as e:
        raise ImportError(f"granet sweeps need dask, pandas and pyarrow: {INSTALL_HINT}") from e


# -- the scenes of a sweep ------------------------------------------------------------------


@dataclasses.dataclass
class _Job:
    """One scene of a sweep: its row's identity and the TOML text a worker solves."""

    params: dict[str, Any]
    name: Optional[str]
    path: Optional[str]
    key: str
    text: Optional[str]
    """The scene as canonical TOML; None when it did not parse (then `error` says why)."""
    error: Optional[str] = None
    size: int = 1
    """Particles times load steps: the rough cost of the solve, for automatic chunks."""


def _plain(value: Any) -> Any:
    """Numpy arrays and scalars as Python lists and numbers, for hashing, columns and TOML."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _hash(data: Any) -> str:
    """A stable hash of plain data: sha256 of its JSON with sorted keys, 32 hex digits."""
    text = json.dumps(_plain(data), sort_keys=True, separators=(",", ":"), default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def _describe(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}"


def _scene_job(scene: granet.Scene, params: dict[str, Any], path: Optional[str]) -> _Job:
    data = scene.to_dict()
    return _Job(params, scene.name, path, _hash(data), scene.to_toml(), size=_size(data))


def _failed_job(
    params: dict[str, Any], path: Optional[str], raw: Any, e: BaseException
) -> _Job:
    """A scene that did not parse; keyed by its raw input, so a fixed file runs again."""
    return _Job(params, None, path, _hash({"unparsed": raw}), None, _describe(e))


def _file_job(path: Union[str, os.PathLike[str]]) -> _Job:
    name = os.fspath(path)
    try:
        with open(name, "rb") as f:
            raw: Any = f.read().decode("utf-8", errors="replace")
    except OSError as e:
        missing = OSError(f"{name}: {e.strerror}")
        return _failed_job({}, name, {"path": os.path.abspath(name)}, missing)
    try:
        scene = granet.Scene.from_file(name)
    except (granet.GranetError, OSError) as e:
        return _failed_job({}, name, raw, e)
    return _scene_job(scene, {}, name)


def _item_job(item: Any, position: int) -> _Job:
    if isinstance(item, granet.Scene):
        return _scene_job(item, {}, None)
    if isinstance(item, (str, os.PathLike)):
        return _file_job(item)
    if isinstance(item, Mapping):
        try:
            scene = granet.Scene.from_dict(item)
        except granet.GranetError as e:
            return _failed_job({}, None, item, e)
        return _scene_job(scene, {}, None)
    raise GridError(
        f"scenes[{position}]: expected a scene file path, a granet.Scene or a scene dict, "
        f"got {type(item).__name__}"
    )


def _flatten(vary: Mapping[str, Any], prefix: str = "") -> dict[str, list[Any]]:
    """Dotted keys and their values; a nested table (TOML's unquoted ``model.d``) is a path."""
    flat: dict[str, list[Any]] = {}
    for key, values in vary.items():
        if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
            raise GridError(f"vary.{prefix}{key}: a key is a dotted path such as model.d")
        dotted = f"{prefix}{key}"
        if isinstance(values, Mapping):
            flat.update(_flatten(values, dotted + "."))
            continue
        values = _plain(values)
        if not isinstance(values, list):
            raise GridError(
                f"vary.{dotted}: expected a list of values, got {values!r} "
                f"({type(values).__name__})"
            )
        if not values:
            raise GridError(f"vary.{dotted}: an empty list gives no scenes")
        if dotted in flat:
            raise GridError(f"vary.{dotted}: given twice")
        flat[dotted] = values
    return flat


def _assign(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for ``dotted = "a.b.c"``; a number indexes a list, a
    missing table is made."""
    parts = dotted.split(".")
    node: Any = data
    for depth, part in enumerate(parts):
        here = ".".join(parts[:depth]) or "the scene"
        last = depth == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit():
                raise GridError(f"vary.{dotted}: {here} is a list; index it with a number")
            index = int(part)
            if index >= len(node):
                raise GridError(f"vary.{dotted}: {here} has {len(node)} entries")
            if last:
                node[index] = value
            else:
                node = node[index]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                node = node.setdefault(part, {})
        else:
            raise GridError(f"vary.{dotted}: {here} is {node!r}, not a table or a list")


def _base_scene(base: Any, where: str, folder: Optional[str] = None) -> granet.Scene:
    if base is None:
        return granet.Scene.default()
    if isinstance(base, granet.Scene):
        return base
    try:
        if isinstance(base, (str, os.PathLike)):
            path = os.fspath(base)
            if folder is not None and not os.path.isabs(path):
                path = os.path.join(folder, path)
            return granet.Scene.from_file(path)
        if isinstance(base, Mapping):
            return granet.Scene.from_dict(base)
    except OSError as e:
        raise GridError(f"{where}: cannot read {base}: {e.strerror or e}") from e
    except granet.GranetError as e:
        raise GridError(f"{where}: {e}") from e
    raise GridError(
        f"{where}: expected a scene file path, a granet.Scene or a scene table, "
        f"got {type(base).__name__}"
    )


def _grid_jobs(base: granet.Scene, vary: Mapping[str, Any]) -> tuple[list[str], list[_Job]]:
    """Every combination of the varied values (the first key varies slowest)."""
    flat = _flatten(vary)
    if not flat:
        raise GridError("vary: no key to vary")
    for key in flat:
        if (key in COLUMNS and key != "name") or key in _KINDS or _order_k(key) is not None:
            raise GridError(f"vary.{key}: the name of a result column, not a scene key")
    keys = list(flat)
    template = base.to_dict()
    jobs = []
    for combination in itertools.product(*flat.values()):
        params = dict(zip(keys, combination))
        data = copy.deepcopy(template)
        for key, value in params.items():
            _assign(data, key, value)
        try:
            scene = granet.Scene.from_dict(data)
        except granet.GranetError as e:
            jobs.append(_failed_job(params, None, data, e))
        else:
            jobs.append(_scene_job(scene, params, None))
    return keys, jobs


def _load_toml(text: str) -> dict[str, Any]:
    try:
        import tomllib  # type: ignore[import-not-found,unused-ignore]
    except ImportError:  # Python < 3.11
        try:
            import tomli as tomllib  # type: ignore[import-not-found,no-redef,unused-ignore]
        except ImportError as e:
            raise ImportError(
                "reading a grid file on Python < 3.11 needs tomli: pip install tomli"
            ) from e
    data: dict[str, Any] = tomllib.loads(text)
    return data


def read_grid(path: Union[str, os.PathLike[str]]) -> tuple[granet.Scene, dict[str, Any]]:
    """Read a grid file: the base scene and the ``vary`` table (docs/sweeps.md).

    TOML, or JSON when the name ends in ``.json``: ``base`` is a scene file (relative to the
    grid file) or an inline scene table, the embedded default scene when absent; ``vary`` maps
    dotted keys of the scene to lists of values.

    Raises
    ------
    GridError
        When the file cannot be read or parsed, or a field is wrong; the message names it.
    """
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise GridError(f"{name}: cannot read the grid file: {e.strerror or e}") from e
    try:
        data = json.loads(text) if name.lower().endswith(".json") else _load_toml(text)
    except ValueError as e:  # json.JSONDecodeError and tomllib.TOMLDecodeError
        raise GridError(f"{name}: not a grid file: {e}") from e
    if not isinstance(data, dict):
        raise GridError(f"{name}: a grid is a table with `base` and `vary`")
    return _grid_parts(data, name, os.path.dirname(os.path.abspath(name)))


def _grid_parts(
    data: Mapping[str, Any], where: str, folder: Optional[str]
) -> tuple[granet.Scene, dict[str, Any]]:
    unknown = [k for k in data if k not in _GRID_KEYS]
    if unknown:
        raise GridError(f"{where}: unknown key `{unknown[0]}` (a grid has `base` and `vary`)")
    vary = data.get("vary")
    if not isinstance(vary, Mapping):
        raise GridError(f"{where}: vary: expected a table of dotted keys and lists of values")
    return _base_scene(data.get("base"), f"{where}: base", folder), dict(vary)


def _expand(scenes_or_grid: Any, base: Any) -> tuple[list[str], list[_Job]]:
    """The varied keys and the jobs of a sweep's input, in order."""
    if isinstance(scenes_or_grid, (str, os.PathLike)):
        scene, vary = read_grid(scenes_or_grid)
        if base is not None:
            raise GridError("base: the grid file gives the base scene")
        try:
            return _grid_jobs(scene, vary)
        except GridError as e:
            raise GridError(f"{os.fspath(scenes_or_grid)}: {e}") from e
    if isinstance(scenes_or_grid, Mapping):
        if "vary" in scenes_or_grid:
            if base is not None:
                raise GridError("base: give it inside the grid or as base=, not both")
            scene, vary = _grid_parts(scenes_or_grid, "grid", None)
        else:
            scene, vary = _base_scene(base, "base"), dict(scenes_or_grid)
        return _grid_jobs(scene, vary)
    if isinstance(scenes_or_grid, granet.Scene) or not isinstance(scenes_or_grid, (list, tuple)):
        raise GridError(
            "scenes_or_grid: expected a list of scenes or scene files, a grid dict "
            f"or a grid file, got {type(scenes_or_grid).__name__}"
        )
    if base is not None:
        raise GridError("base: only for a grid")
    return [], [_item_job(item, i) for i, item in enumerate(scenes_or_grid)]


# -- the work of a worker -------------------------------------------------------------------


def _peak_rss() -> Optional[int]:
    """This process's peak resident memory in bytes (Rust allocations included); None where
    the platform does not say (Windows)."""
    try:
        import resource
    except ImportError:  # pragma: no cover
        return None
    peak = int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    return peak if sys.platform == "darwin" else peak * 1024


def _outcome(result: granet.Result) -> dict[str, Any]:
    counts: Optional[granet.Counts] = result._optional("counts")
    theorem: Optional[granet.Theorem] = result._optional("theorem")
    certificate = result.solver.certificate
    return {
        "status": str(result.status),
        "message": result.message,
        "particles": len(result.radii),
        "interior": result.interior,
        "contacts": len(result.edges),
        "solid": None if counts is None else counts.solid,
        "broken": None if counts is None else counts.broken,
        "undecided": None if counts is None else counts.undecided,
        "theorem": None if theorem is None else theorem.holds,
        "verified": certificate.verified,
        "epsilon": certificate.epsilon,
        "solver": str(result.solver.name),
        "energy": result.energy,
        "warnings": "\n".join(result.warnings) or None,
    }


@dataclasses.dataclass(frozen=True)
class _Request:
    """The columns a sweep asks for beyond :data:`COLUMNS`, sent to the workers."""

    rigid_clusters: bool = False
    percolates: Optional[tuple[str, str]] = None
    order_parameter: tuple[int, ...] = ()
    add_columns: Optional[Callable[[granet.Result], Mapping[str, Any]]] = None

    @property
    def clusters(self) -> bool:
        return self.rigid_clusters or self.percolates is not None

    def columns(self) -> list[str]:
        """The fixed extra columns, in order."""
        names = ["rigid_clusters", "largest_cluster", "rattlers", "floppy_modes"]
        out = names if self.rigid_clusters else []
        if self.percolates is not None:
            out = out + ["percolates"]
        return out + [f"order_parameter_{k}" for k in self.order_parameter]

    def complete(self, row: Mapping[str, Any]) -> bool:
        """Whether a row read back from `out` holds every column asked for."""
        if row.get("status") == "optimal":
            if any(row.get(c) is None for c in self.columns() if not c.startswith("order_")):
                return False
            if any(c not in row for c in self.columns()):
                return False
        return self.add_columns is None or row.get("status") == "error" or (
            row.get(ADDED) is not None
        )


def _order_k(column: str) -> Optional[int]:
    """K of a column ``order_parameter_K``, else None."""
    prefix = "order_parameter_"
    if column.startswith(prefix) and column[len(prefix):].isdigit():
        return int(column[len(prefix):])
    return None


def _extras(result: granet.Result, request: _Request) -> dict[str, Any]:
    """The fixed extra columns of one result; missing values without a solution."""
    row: dict[str, Any] = {c: None for c in request.columns()}
    if not result.solved:
        return row
    if request.clusters:
        rc = result.rigid_clusters
        if request.rigid_clusters:
            row.update(
                rigid_clusters=len(rc.clusters),
                largest_cluster=len(rc.clusters[0].particles) if rc.clusters else 0,
                rattlers=len(rc.rattlers),
                floppy_modes=rc.floppy_modes.generic,
            )
        if request.percolates is not None and rc.percolates is not None:
            row["percolates"] = rc.percolates.holds
    for k in request.order_parameter:
        rho = result.order_parameter(k)
        finite = rho[rho == rho]
        row[f"order_parameter_{k}"] = float(finite.mean()) if len(finite) else None
    return row


def _added(result: granet.Result, request: _Request, taken: Sequence[str]) -> dict[str, Any]:
    """The columns `add_columns` gives `result`, with the names it gave under :data:`ADDED`."""
    assert request.add_columns is not None
    added = request.add_columns(result)
    if not isinstance(added, Mapping):
        raise TypeError(f"returned a {type(added).__name__}, not a mapping of column names")
    row: dict[str, Any] = {}
    for name, value in added.items():
        if (not isinstance(name, str) or name in taken or name == ADDED or name in _KINDS
                or _order_k(name) is not None):
            raise ValueError(f"the column {name!r} is one of the sweep's own")
        row[name] = _plain(value)
    row[ADDED] = json.dumps(list(row))
    return row


def _quiet_core_log() -> None:
    """Keep the core's warnings in the worker off stderr when nothing handles them (Python's
    last-resort handler); each row has them in `warnings`."""
    logger = logging.getLogger("granet")
    if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
        logger.addHandler(logging.NullHandler())


def _scene_for(text: str, request: _Request) -> granet.Scene:
    """The scene of `text` with the outputs `request` needs switched on."""
    scene = granet.Scene.from_toml(text)
    if not request.clusters:
        return scene
    data = scene.to_dict()
    outputs = data.setdefault("outputs", {})
    outputs["rigid_clusters"] = True
    if request.percolates is not None:
        outputs["percolates"] = list(request.percolates)
    return granet.Scene.from_dict(data)


def _solve_text(text: str, request: _Request = _Request()) -> dict[str, Any]:
    """Parse and solve one scene; any failure but running out of memory is the row's error."""
    _quiet_core_log()
    before = _peak_rss()
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            # the row says verified False, and the warning is in its warnings
            warnings.simplefilter("ignore", granet.UncertifiedWarning)
            result = _scene_for(text, request).solve()
            row = _outcome(result)
            row.update(_extras(result, request))
        row["error"] = None
    except MemoryError:
        raise  # the cluster's to handle: the task fails and is retried
    except Exception as e:
        row = {"status": "error", "error": _describe(e)}
    else:
        if request.add_columns is not None:
            try:
                row.update(_added(result, request, [*COLUMNS, *row]))
            except MemoryError:
                raise
            except Exception as e:  # the solve stands; the next sweep into `out` adds again
                row["error"] = f"add_columns: {_describe(e)}"
    row["seconds"] = time.perf_counter() - start
    after = _peak_rss()
    row["peak_rss_bytes"] = after
    row["peak_rss_growth_bytes"] = None if after is None or before is None else after - before
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def _solve_texts(texts: list[str], request: _Request = _Request()) -> list[dict[str, Any]]:
    """The task a worker runs: one row per scene text, in order."""
    return [_solve_text(text, request) for text in texts]


# -- rows, frames and the Parquet dataset ---------------------------------------------------


def _row(job: _Job, outcome: Mapping[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = dict(job.params)
    row.update({column: None for column in COLUMNS})
    row.update(outcome)
    row.update(name=job.name, path=job.path, key=job.key)
    if "name" in job.params:
        row["name"] = job.params["name"]
    return row


def _note_columns(columns: list[str], row: Mapping[str, Any]) -> None:
    """Append the columns `add_columns` gave `row` that `columns` lacks, in their order."""
    added = row.get(ADDED)
    if added is not None:
        for name in json.loads(added):
            if name not in columns:
                columns.append(name)


def _stored_columns(columns: list[str], rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The columns of a Parquet part: the frame's, and :data:`ADDED` when a row has it."""
    return columns + [ADDED] if any(ADDED in r for r in rows) else columns


def _request(
    rigid_clusters: bool,
    percolates: Optional[Sequence[str]],
    order_parameter: Sequence[int],
    add_columns: Optional[Callable[[granet.Result], Mapping[str, Any]]],
) -> _Request:
    """The sweep's extra columns, checked."""
    if not isinstance(rigid_clusters, bool):
        raise GridError(f"rigid_clusters: {rigid_clusters!r} is not True or False")
    pair: Optional[tuple[str, str]] = None
    if percolates is not None:
        if isinstance(percolates, str) or len(percolates) != 2 or not all(
            isinstance(g, str) for g in percolates
        ):
            raise GridError(f"percolates: {percolates!r} is not two group names")
        pair = (percolates[0], percolates[1])
    if isinstance(order_parameter, (str, int)):
        raise GridError(f"order_parameter: {order_parameter!r} is not a list of hop radii")
    ks = []
    for k in order_parameter:
        if isinstance(k, bool) or not isinstance(k, int) or k < 0:
            raise GridError(f"order_parameter: {k!r} is not a non-negative integer")
        ks.append(k)
    if add_columns is not None and not callable(add_columns):
        raise GridError(f"add_columns: {add_columns!r} is not callable")
    return _Request(rigid_clusters, pair, tuple(dict.fromkeys(ks)), add_columns)


def _error_row(job: _Job, status: str, error: str) -> dict[str, Any]:
    return _row(job, {"status": status, "error": error})


def _column_kind(values: Sequence[Any]) -> str:
    """int, float, bool, str or object: the one kind of the non-missing values."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return "bool"
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return "int"
    if present and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in present
    ):
        return "float"
    if all(isinstance(v, str) for v in present):
        return "str"
    return "object"


def _kind(column: str, values: Sequence[Any]) -> str:
    if column in _KINDS:
        return _KINDS[column]
    if column in COLUMNS or column == ADDED:
        return "str"
    if _order_k(column) is not None:
        return "float"
    return _column_kind(values)


def _frame(rows: list[dict[str, Any]], columns: list[str]) -> pandas.DataFrame:
    """The DataFrame of `rows`: counts as nullable integers, verdicts as nullable booleans,
    text as objects with None where missing."""
    import pandas as pd

    data: dict[str, Any] = {}
    for column in columns:
        values = [row.get(column) for row in rows]
        kind = _kind(column, values)
        if kind == "int":
            data[column] = pd.Series(values, dtype="Int64")
        elif kind == "bool":
            data[column] = pd.Series(values, dtype="boolean")
        elif kind == "float":
            data[column] = pd.Series(
                [float("nan") if v is None else float(v) for v in values], dtype="float64"
            )
        else:
            data[column] = pd.Series(values, dtype=object)
    return pd.DataFrame(data, columns=columns)


def _arrow_table(rows: list[dict[str, Any]], columns: list[str]) -> Any:
    """`rows` as a pyarrow Table; a varied column whose values no one Arrow type holds is
    written as JSON text."""
    import pyarrow as pa  # type: ignore[import-untyped,unused-ignore]

    types = {"int": pa.int64(), "float": pa.float64(), "bool": pa.bool_(), "str": pa.string()}
    arrays = []
    for column in columns:
        values = [row.get(column) for row in rows]
        kind = _kind(column, values)
        if kind == "float":
            values = [None if v is None else float(v) for v in values]
        if kind in types:
            arrays.append(pa.array(values, type=types[kind]))
            continue
        try:
            arrays.append(pa.array(values))
        except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError):
            arrays.append(pa.array([None if v is None else json.dumps(v) for v in values]))
    return pa.Table.from_arrays(arrays, names=columns)


def _stored(column: str, value: Any) -> Any:
    """A value read from a part as a sweep writes it: NaN as None (a file written by pandas),
    a whole float as an int in an integer column."""
    if isinstance(value, float):
        if value != value:
            return None
        if _KINDS.get(column) == "int" and value.is_integer():
            return int(value)
    return value


def _number(name: str) -> int:
    """The sequence number of a part file ``part-NNNNNN-TOKEN.parquet``; -1 if it has none."""
    try:
        return int(name.split("-")[1].split(".")[0])
    except (IndexError, ValueError):
        return -1


class _Dataset:
    """The Parquet dataset of a sweep's `out`: a directory of part files, each written to a
    hidden temporary name and renamed, so an interrupted write leaves no part half written."""

    def __init__(self, path: Union[str, os.PathLike[str]]) -> None:
        self.path = os.fspath(path)
        if os.path.exists(self.path) and not os.path.isdir(self.path):
            raise GridError(
                f"out: {self.path} is a file; a sweep writes a directory of Parquet parts there"
            )
        self.token = uuid.uuid4().hex[:8]

    def parts(self) -> list[str]:
        """The part files, oldest first."""
        if not os.path.isdir(self.path):
            return []
        names = [
            n for n in os.listdir(self.path) if n.startswith("part-") and n.endswith(".parquet")
        ]
        return [os.path.join(self.path, n) for n in sorted(names, key=lambda n: (_number(n), n))]

    def load(self) -> tuple[dict[str, dict[str, Any]], list[str]]:
        """The stored row of each key (a finished row over a lost one, then the latest) and the
        parts read."""
        import pyarrow.parquet as pq  # type: ignore[import-untyped,unused-ignore]

        rows: dict[str, dict[str, Any]] = {}
        parts = self.parts()
        for part in parts:
            for row in pq.read_table(part).to_pylist():
                row = {c: _stored(c, v) for c, v in row.items()}
                key = row.get("key")
                if key is None:
                    continue
                old = rows.get(key)
                if old is None or old.get("status") == "lost" or row.get("status") != "lost":
                    rows[key] = row
        return rows, parts

    def write(self, rows: list[dict[str, Any]], columns: list[str]) -> None:
        import pyarrow.parquet as pq

        if not rows:
            return
        os.makedirs(self.path, exist_ok=True)
        number = max([_number(os.path.basename(p)) + 1 for p in self.parts()], default=0)
        name = f"part-{number:06d}-{self.token}.parquet"
        temporary = os.path.join(self.path, f".{name}.tmp")
        pq.write_table(_arrow_table(rows, columns), temporary)
        os.replace(temporary, os.path.join(self.path, name))

    def compact(self, order: Sequence[str], columns: Sequence[str]) -> None:
        """Merge every part into one, a row per key: the keys of `order` first, in that order,
        then the other scenes' rows as they were; `columns` first. Nothing is written when the
        one part is so already (one sweep writes to a dataset at a time)."""
        stored, parts = self.load()
        if not parts:
            return
        keys = [k for k in dict.fromkeys(order) if k in stored]
        ordered = set(keys)
        keys += [k for k in stored if k not in ordered]
        if len(parts) == 1 and list(stored) == keys:
            return
        names = [*columns, *(c for row in stored.values() for c in row)]
        self.write([stored[k] for k in keys], list(dict.fromkeys(names)))
        for part in parts:
            os.remove(part)
        for name in os.listdir(self.path):  # what an interrupted write left
            if name.startswith(".part-") and name.endswith(".tmp"):
                os.remove(os.path.join(self.path, name))


# -- running ---------------------------------------------------------------------------------


class _Progress:
    """The progress shown while a sweep runs: a callback, tqdm, a status line on a terminal's
    stderr, or nothing."""

    def __init__(self, progress: Progress, total: int) -> None:
        self.total = total
        self.callback = progress if callable(progress) else None
        self.bar: Any = None
        self.line = False
        self.shown = 0.0
        if progress is True:
            try:
                from tqdm.auto import tqdm  # type: ignore[import-untyped,unused-ignore]
            except ImportError:
                self.line = sys.stderr.isatty()
            else:
                self.bar = tqdm(total=total, unit="scene", desc="granet sweep")

    def update(self, done: int, errors: int) -> None:
        if self.bar is not None:
            self.bar.update(done - self.bar.n)
            if errors:
                self.bar.set_postfix(errors=errors, refresh=False)
        elif self.line and (time.monotonic() - self.shown > 0.2 or done == self.total):
            self.shown = time.monotonic()
            sys.stderr.write(f"\rgranet sweep: {done}/{self.total} scenes, {errors} errors")
            sys.stderr.flush()
        if self.callback is not None:
            self.callback(done, self.total)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.line:
            sys.stderr.write("\n")


def connect(
    client: Any, scheduler: Optional[str], workers: Optional[int]
) -> tuple[Any, list[Any]]:
    """The client to run on (the given one, one of `scheduler`, or a LocalCluster of `workers`
    processes), and what to close afterwards (what this call started)."""
    from distributed import Client, LocalCluster  # type: ignore[import-untyped,unused-ignore]

    if client is not None:
        return client, []
    if scheduler is not None:
        try:
            started = Client(scheduler)  # type: ignore[no-untyped-call,unused-ignore]
        except ValueError as e:  # not an address
            raise GridError(f"scheduler: {e}") from e
        return started, [started]
    _check_main_guard()
    try:
        cluster = LocalCluster(  # type: ignore[no-untyped-call,unused-ignore]
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # a free port: the dashboard, when bokeh is installed
        )
    except Exception as e:  # the workers' own failure to start, when the check above missed it
        if "bootstrapping phase" in str(e) or (
            "Nanny" in f"{type(e).__name__} {e}" and _unguarded_script() is not None
        ):
            raise GridError(GUARD_MESSAGE) from e
        raise
    started = Client(cluster)  # type: ignore[no-untyped-call,unused-ignore]
    return started, [started, cluster]


def _unguarded_script() -> Optional[str]:
    """The script run as ``__main__`` when this call comes from its top level outside an
    ``if __name__ == "__main__":`` block, else None (a notebook, ``-c``, a guarded call)."""
    import ast
    import inspect

    frame = inspect.currentframe()
    while frame is not None:
        if frame.f_code.co_name == "<module>" and frame.f_globals.get("__name__") in (
            "__main__", "__mp_main__"
        ):
            break
        frame = frame.f_back
    if frame is None:
        return None
    path = frame.f_code.co_filename
    line = frame.f_lineno
    main = getattr(sys.modules.get("__main__"), "__file__", None)
    # only a script's processes import it again (a notebook's __main__ has no file)
    if main is None or os.path.abspath(main) != os.path.abspath(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            tree = ast.parse(f.read(), path)
    except (OSError, SyntaxError, ValueError):
        return None

    def is_guard(node: ast.stmt) -> bool:
        test = getattr(node, "test", None)
        return isinstance(node, ast.If) and isinstance(test, ast.Compare) and "__main__" in (
            ast.unparse(test)
        ) and "__name__" in ast.unparse(test)

    for node in tree.body:
        end = getattr(node, "end_lineno", node.lineno)
        if node.lineno <= line <= end:
            return None if is_guard(node) else path
    return None


def _check_main_guard() -> None:
    """Raise :data:`GUARD_MESSAGE` before a local cluster is started from a script's top level
    without the ``__main__`` guard, or from the worker process that imports such a script."""
    import multiprocessing

    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise GridError(GUARD_MESSAGE)  # a spawned process still importing the script
    script = _unguarded_script()
    if script is not None:
        raise GridError(f"{script}: {GUARD_MESSAGE}")


TASK_PARTICLES = 8192
"""The particles (times load steps) an automatic chunk gathers into one task, so that the
cluster's own cost per task is small beside the solving (docs/sweeps.md, benchmark)."""


def _size(data: Mapping[str, Any]) -> int:
    """Particles times load steps of a scene dict: the rough cost of solving it."""
    packing = data.get("packing") or {}
    steps = (data.get("effects") or {}).get("steps") or 1
    try:
        if packing.get("particles") is not None:
            return len(packing["particles"]) * int(steps)
        generator = packing.get("generator") or {}
        return int(generator["nx"]) * int(generator["ny"]) * int(steps)
    except (KeyError, TypeError, ValueError):
        return TASK_PARTICLES


def _chunks(
    keys: list[str], sizes: Mapping[str, int], chunk: Optional[int], most: int
) -> Iterator[list[str]]:
    """The scenes of each task: `chunk` each, or (``None``) scenes in order until they hold
    :data:`TASK_PARTICLES`, at most `most` a task."""
    if chunk is not None:
        for start in range(0, len(keys), chunk):
            yield keys[start : start + chunk]
        return
    group: list[str] = []
    total = 0
    for key in keys:
        group.append(key)
        total += sizes[key]
        if total >= TASK_PARTICLES or len(group) >= most:
            yield group
            group, total = [], 0
    if group:
        yield group


def sweep(
    scenes_or_grid: Union[Sequence[SceneInput], Mapping[str, Any], str, "os.PathLike[str]"],
    *,
    base: Optional[Union[granet.Scene, Mapping[str, Any], str, "os.PathLike[str]"]] = None,
    client: Any = None,
    scheduler: Optional[str] = None,
    workers: Optional[int] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    progress: Progress = False,
    retries: int = 3,
    chunk: Optional[int] = None,
    flush_seconds: float = 5.0,
    rigid_clusters: bool = False,
    percolates: Optional[tuple[str, str]] = None,
    order_parameter: Sequence[int] = (),
    add_columns: Optional[Callable[[granet.Result], Mapping[str, Any]]] = None,
) -> pandas.DataFrame:
    """Solve many scenes on a Dask cluster; one row per scene.

    Parameters
    ----------
    scenes_or_grid : list, dict, str or path-like
        A list of scene files, :class:`granet.Scene` objects or scene dicts; or a grid, a dict
        ``{"base": scene, "vary": {"model.d": [1e3, 1e4], ...}}`` (or the ``vary`` dict alone,
        with `base`); or a grid file (docs/sweeps.md). A grid gives every combination of the
        varied values, the first key varying slowest.
    base : Scene, dict, str or path-like, optional
        The base scene of a ``vary`` dict; default: the embedded default scene.
    client : distributed.Client, optional
        Run on this client (left open).
    scheduler : str, optional
        The address of a running scheduler, e.g. ``"tcp://host:8786"``.
    workers : int, optional
        Worker processes of the local cluster started without `client` or `scheduler`;
        default: the number of cores. Each has one thread.
    out : str or path-like, optional
        A directory to write the rows into as Parquet parts as they arrive, read back by
        ``pandas.read_parquet(out)``. Scenes already there (by `key`) are not solved again; a
        ``lost`` row is.
    progress : bool or callable
        ``True``: a tqdm bar, or a status line when stderr is a terminal; a callable is called
        as ``progress(done, total)`` as scenes finish (after each task).
    retries : int
        How often a failed or cancelled task is submitted again before its scenes are ``lost``;
        a worker that dies counts against the scheduler's ``allowed-failures`` (default 3).
    chunk : int, optional
        Scenes per task. Default: consecutive scenes until they hold about 8192 particles
        (times load steps), at most 32 and leaving four tasks per worker thread; a task each
        for larger scenes. More scenes a task amortize the cluster's cost per task.
    flush_seconds : float
        The longest time rows wait in memory before they are written to `out`.
    rigid_clusters : bool
        Add the columns ``rigid_clusters``, ``largest_cluster``, ``rattlers`` and
        ``floppy_modes`` (:data:`EXTRA_COLUMNS`; the workers compute the rigid clusters).
    percolates : (str, str), optional
        Add the column ``percolates``: whether one rigid cluster joins these two groups.
    order_parameter : sequence of int
        Add a column ``order_parameter_K`` for each hop radius K: the mean of
        ``Result.order_parameter(K)`` over the particles whose ball holds an edge.
    add_columns : callable, optional
        ``add_columns(result)`` is called in the worker on each scene's
        :class:`granet.Result` and returns a mapping of more columns (plain values: numbers,
        strings, booleans, None). It is pickled to the workers, so a function of a script or a
        lambda does. When it raises, the row keeps the solve and says why in ``error``.

    Returns
    -------
    pandas.DataFrame
        One row per scene, in input order: one column per varied key, then :data:`COLUMNS`,
        then the columns asked for (:data:`EXTRA_COLUMNS`, then those of `add_columns` in
        the order they first appear).
        ``frame.attrs`` has ``ran`` (scenes solved now), ``tasks`` (the tasks they took),
        ``skipped`` (rows read from `out`), ``task_seconds`` (the seconds of the scenes solved
        now) and ``out``.

    Raises
    ------
    GridError
        For a bad grid or option (a ``ValueError`` naming the field). A scene that fails is a
        row with its ``error`` instead.
    ImportError
        Without dask, pandas or pyarrow (``pip install granet[dask]``).

    Examples
    --------
    >>> frame = sweep({"packing.generator.seed": [0, 1, 2]}, base=granet.Scene.hex(8, 8),
    ...               workers=2)  # doctest: +SKIP
    >>> frame.attrs["ran"], list(frame.status)  # doctest: +SKIP
    (3, ['optimal', 'optimal', 'optimal'])
    """
    _require()
    if client is not None and scheduler is not None:
        raise GridError("client, scheduler: give one of them, not both")
    if workers is not None and (client is not None or scheduler is not None):
        raise GridError("workers: only for the local cluster, not with client or scheduler")
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise GridError(f"workers: {workers!r} is not a positive integer")
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise GridError(f"retries: {retries!r} is not a non-negative integer")
    if chunk is not None and (
        isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1
    ):
        raise GridError(f"chunk: {chunk!r} is not a positive integer")
    request = _request(rigid_clusters, percolates, order_parameter, add_columns)
    keys, jobs = _expand(scenes_or_grid, base)
    columns = keys + [c for c in COLUMNS if c not in keys] + request.columns()
    dataset = _Dataset(out) if out is not None else None
    stored = dataset.load()[0] if dataset is not None else {}

    rows: list[Optional[dict[str, Any]]] = [None] * len(jobs)
    fresh: list[dict[str, Any]] = []  # rows made here, for `out`
    todo: dict[str, list[int]] = {}  # key -> the jobs it answers
    skipped = 0
    for i, job in enumerate(jobs):
        old = stored.get(job.key)
        if old is not None and old.get("status") != "lost" and request.complete(old):
            names = [*COLUMNS, *request.columns()]
            if request.add_columns is not None and old.get(ADDED) is not None:
                names += [ADDED, *json.loads(old[ADDED])]
            row = _row(job, {c: old.get(c) for c in names})
            _note_columns(columns, row)
            rows[i] = row
            skipped += 1
        elif job.text is None:
            rows[i] = _error_row(job, "error", job.error or "")
            fresh.append(rows[i])  # type: ignore[arg-type]
        else:
            todo.setdefault(job.key, []).append(i)

    finished = False
    tasks = [0]
    try:
        if todo:
            tasks[0] = _run(
                jobs, todo, rows, fresh, columns, dataset, client, scheduler, workers,
                progress, retries, chunk, flush_seconds, request,
            )
        finished = True
    finally:
        if dataset is not None:
            dataset.write(fresh, _stored_columns(columns, fresh))
            if finished:
                dataset.compact([job.key for job in jobs], columns)
    frame = _frame([r for r in rows if r is not None], [c for c in columns if c != ADDED])
    busy = [(rows[i[0]] or {}).get("seconds") for i in todo.values()]
    frame.attrs.update(
        ran=len(todo),
        tasks=tasks[0],
        skipped=skipped,
        task_seconds=sum(b for b in busy if b is not None),
        out=None if out is None else os.fspath(out),
    )
    return frame


def _run(
    jobs: list[_Job],
    todo: dict[str, list[int]],
    rows: list[Optional[dict[str, Any]]],
    fresh: list[dict[str, Any]],
    columns: list[str],
    dataset: Optional[_Dataset],
    client: Any,
    scheduler: Optional[str],
    workers: Optional[int],
    progress: Progress,
    retries: int,
    chunk: Optional[int],
    flush_seconds: float,
    request: _Request,
) -> int:
    """Submit the scenes of `todo` and fill `rows` as they finish, appending each new row to
    `fresh`; every `flush_seconds` `fresh` is written to `dataset` and emptied. Returns the
    number of tasks."""
    from distributed import as_completed

    client, started = connect(client, scheduler, workers)
    token = uuid.uuid4().hex[:8]
    threads = max(1, sum(client.nthreads().values()))
    # an automatic chunk leaves at least four tasks per worker thread
    most = max(1, min(32, len(todo) // (4 * threads)))
    sizes = {key: jobs[i[0]].size for key, i in todo.items()}
    chunks = list(_chunks(list(todo), sizes, chunk, most))
    attempts = [0] * len(chunks)
    window = 2000  # tasks in flight: enough to keep thousands of workers busy
    shown = _Progress(progress, len(todo))
    done = errors = 0
    flushed = time.monotonic()
    chunk_of: dict[Any, int] = {}

    def submit(c: int) -> Any:
        texts = [jobs[todo[key][0]].text for key in chunks[c]]
        future = client.submit(
            _solve_texts, texts, request, key=f"granet-sweep-{token}-{c}-{attempts[c]}",
            pure=False, retries=retries,
        )
        chunk_of[future.key] = c
        return future

    def record(c: int, outcomes: list[dict[str, Any]]) -> None:
        nonlocal done, errors
        for key, outcome in zip(chunks[c], outcomes):
            for i in todo[key]:
                rows[i] = _row(jobs[i], outcome)
                _note_columns(columns, rows[i])  # type: ignore[arg-type]
                fresh.append(rows[i])  # type: ignore[arg-type]
            done += 1
            errors += outcome.get("error") is not None

    try:
        pending = iter(range(len(chunks)))
        # with_results: the results are gathered in the background as tasks finish
        running = as_completed(  # type: ignore[no-untyped-call,unused-ignore]
            [submit(c) for c in itertools.islice(pending, window)],
            with_results=True,
            raise_errors=False,
        )
        for future, value in running:
            c = chunk_of.pop(future.key)
            if future.status == "finished":
                outcomes = value
            elif future.cancelled() and attempts[c] < retries:
                attempts[c] += 1  # cancelled by a restart of the cluster: run it again
                running.add(submit(c))  # type: ignore[no-untyped-call,unused-ignore]
                continue
            else:  # the task's error (type, value, traceback), KilledWorker, a cancellation
                error = value[1] if isinstance(value, tuple) else value
                outcomes = [{"status": "lost", "error": _describe(error)}] * len(chunks[c])
            record(c, outcomes)
            for following in itertools.islice(pending, 1):
                running.add(submit(following))  # type: ignore[no-untyped-call,unused-ignore]
            shown.update(done, errors)
            if dataset is not None and time.monotonic() - flushed > flush_seconds:
                dataset.write(fresh, _stored_columns(columns, fresh))
                del fresh[:]
                flushed = time.monotonic()
    finally:
        shown.close()
        for thing in started:
            thing.close()
    return len(chunks)


# -- the shell command -----------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="granet sweep",
        description="Solve every scene of a parameter grid on a Dask cluster (docs/sweeps.md)",
    )
    parser.add_argument("grid", help="The grid file: TOML (or JSON) with `base` and `vary`")
    parser.add_argument("--out", help="Write the rows to this Parquet dataset; resume from it")
    parser.add_argument("--scheduler", help="The address of a running Dask scheduler")
    parser.add_argument("--workers", type=int, help="Worker processes of the local cluster")
    parser.add_argument("--retries", type=int, default=3, help="Retries of a failed task")
    parser.add_argument(
        "--chunk", type=int, help="Scenes per task (default: about 8192 particles a task)"
    )
    parser.add_argument("--quiet", action="store_true", help="No progress bar")
    return parser


def _count(frame: pandas.DataFrame, column: str, value: Any) -> int:
    return int((frame[column] == value).fillna(False).sum())


def summary(frame: pandas.DataFrame, seconds: Optional[float] = None) -> str:
    """The short human summary ``python -m granet sweep`` prints for a sweep's DataFrame."""
    statuses = frame["status"].value_counts(dropna=True)
    lines = [
        f"scenes     {len(frame)} ({frame.attrs.get('ran', len(frame))} solved, "
        f"{frame.attrs.get('skipped', 0)} already in the results)",
        "status     " + (", ".join(f"{n} {s}" for s, n in statuses.items()) or "none"),
        f"theorem    {_count(frame, 'theorem', True)} hold, {_count(frame, 'theorem', False)} "
        f"fail",
        f"certified  {_count(frame, 'verified', True)} verified, "
        f"{_count(frame, 'verified', False)} not",
    ]
    if seconds is not None:
        busy = frame.attrs.get("task_seconds", float(frame["seconds"].sum()))
        lines.append(f"seconds    {seconds:.1f} wall, {busy:.1f} in the tasks run now")
    failed = frame[frame["error"].notna()]
    params = [c for c in frame.columns if c not in COLUMNS]
    for _, row in failed.head(5).iterrows():
        where = ", ".join(f"{k}={row[k]!r}" for k in params) or row["path"] or row["key"]
        lines.append(f"error      {where}: {row['error']}")
    if len(failed) > 5:
        lines.append(f"error      ... and {len(failed) - 5} more")
    if frame.attrs.get("out"):
        lines.append(f"out        {frame.attrs['out']}")
    return "\n".join(lines) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``python -m granet sweep`` on `argv` (its arguments after ``sweep``; default
    ``sys.argv[1:]``) and return the exit status: 2 for a bad grid or usage, 1 when the sweep
    could not run (dask missing, no scheduler), 130 when interrupted, 0 otherwise, failed
    scenes included.

    Examples
    --------
    >>> main(["grid.toml", "--out", "results.parquet", "--workers", "2"])  # doctest: +SKIP
    0
    """
    args_list = list(sys.argv[1:] if argv is None else argv)
    if len(args_list) >= 2 and args_list[0] == "sweep" and not args_list[1].startswith("-"):
        args_list = args_list[1:]
    try:
        args = _parser().parse_args(args_list)
    except SystemExit as e:  # usage errors and --help
        return e.code if isinstance(e.code, int) else 2
    start = time.perf_counter()
    try:
        frame = sweep(
            args.grid,
            scheduler=args.scheduler,
            workers=args.workers,
            out=args.out,
            progress=not args.quiet,
            retries=args.retries,
            chunk=args.chunk,
        )
    except GridError as e:
        print(f"granet sweep: error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"granet sweep: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # the scheduler could not be reached, or the cluster not started
        where = f"--scheduler {args.scheduler}" if args.scheduler else "the local cluster"
        print(f"granet sweep: error: {where}: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        kept = f"; the rows that arrived are in {args.out}" if args.out else ""
        print(f"granet sweep: interrupted{kept}", file=sys.stderr)
        return 130
    sys.stdout.write(summary(frame, time.perf_counter() - start))
    sys.stdout.flush()
    return 0
