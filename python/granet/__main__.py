"""``python -m granet``: the command line of the ``granet`` binary, over the same Rust core.

Subcommands, flags, printed summary, JSON and exit status are those of the Rust binary::

    python -m granet run [SCENE] [--out RESULT.json] [--json] [--plot FILE] [-v]
    python -m granet check SCENE [--json] [-v]
    python -m granet default-scene
    python -m granet regular-scene NX NY [--radius R] [--jitter J] [--seed S] [--d D]

Exit status: 0 done; 1 done but the problem is infeasible or the solver failed (the JSON says
why), or a computation failed; 2 bad input or usage (the core decides which errors are bad
input, as for the binary). ``--plot`` draws SVG in Rust as the
binary does; any other extension (``.png``, ``.pdf``) is drawn with matplotlib. ``-v`` tells
on stderr each stage and solver phase with its seconds, ``-vv`` also every interior-point
iteration and clarabel's iteration table (the core's messages, through the ``logging`` logger
``granet``). The binary's ``fuzz`` and ``bench`` subcommands are not offered here.
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Optional, Sequence

import granet
from granet import _core


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="granet",
        description="Solid and broken contacts of a pre-stressed 2D granular packing",
    )
    parser.add_argument("-V", "--version", action="version", version=f"granet {granet.__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = commands.add_parser(
        "run", help="Solve a scene (the embedded dilatant shear box when none is given)"
    )
    run.add_argument("scene", nargs="?", help="The scene file (TOML, or JSON when it ends in .json)")
    run.add_argument("--out", help="Write the result JSON to this file")
    run.add_argument(
        "--json", action="store_true", help="Print the result JSON to stdout instead of the summary"
    )
    run.add_argument("--plot", help="Draw the network into this file (.svg, or .png etc. via matplotlib)")
    _add_verbose(run)
    check = commands.add_parser(
        "check", help="Check the paper's hypotheses only; the scene's QP is not solved (A1 decides feasibility)"
    )
    check.add_argument("scene", help="The scene file")
    check.add_argument(
        "--json", action="store_true", help="Print the result JSON to stdout instead of the summary"
    )
    _add_verbose(check)
    commands.add_parser("default-scene", help="Print the embedded default scene")
    regular = commands.add_parser(
        "regular-scene", help="Print a scene that satisfies every hypothesis by construction"
    )
    regular.add_argument("nx", type=int, help="Disks along the bottom side (>= 3)")
    regular.add_argument("ny", type=int, help="Rows (>= 3)")
    regular.add_argument("--radius", type=float, default=0.5, help="Radius of the disks")
    regular.add_argument("--jitter", type=float, default=0.05, help="Jitter of interior disks")
    regular.add_argument("--seed", type=int, default=0, help="Seed of the jitter and of delta")
    regular.add_argument("--d", type=float, default=1e4, help="The pre-stress scale d")
    return parser


def _add_verbose(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="Tell on stderr what runs: -v each stage and solver phase, -vv every iteration too",
    )


def _log_to_stderr(verbose: int) -> None:
    """The core's messages on stderr, each with the seconds since the start, as the binary's."""
    if verbose <= 0:
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_SecondsFormatter())
    logger = logging.getLogger("granet")
    logger.addHandler(handler)
    logger.setLevel(logging.INFO if verbose == 1 else logging.DEBUG)


class _SecondsFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        return f"[{record.relativeCreated / 1000.0:9.2f} s] {record.getMessage()}"


def _emit(text: str, summary: str, json: bool, out: Optional[str]) -> None:
    if out is not None:
        try:
            with open(out, "w", encoding="utf-8") as f:
                f.write(text)
        except OSError as e:
            raise OSError(f"{out}: {e.strerror or e}") from e
    try:
        if json:
            print(text)
        else:
            sys.stdout.write(summary)
        sys.stdout.flush()
    except BrokenPipeError:
        pass  # a closed pipe is not an error of the run


def _run(args: argparse.Namespace) -> int:
    scene = granet.Scene.from_file(args.scene) if args.scene else granet.Scene.default()
    raster = None
    if args.plot is not None:
        if args.plot.endswith(".svg"):
            data = scene.to_dict()
            data.setdefault("outputs", {})["plot"] = args.plot
            scene = granet.Scene.from_dict(data)
        else:
            raster = args.plot
    # A raster plot needs the per-contact arrays; otherwise run exactly what the scene asks.
    core = scene._core.solve(None, None, True if raster else None)
    if raster is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError as e:
            raise OSError(f"{raster}: drawing it needs matplotlib (pip install matplotlib)") from e
        from granet.plot import save

        save(granet.Result(core, scene), raster)
    _emit(core.to_json(), core.summary(), args.json, args.out)
    return 0 if core.status == "optimal" else 1


def _check(args: argparse.Namespace) -> int:
    report = granet.Scene.from_file(args.scene)._core.check()
    _emit(report.to_json(), report.summary(), args.json, None)
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line on `argv` (default: ``sys.argv[1:]``) and return the exit status.

    Examples
    --------
    >>> main(["default-scene"])  # doctest: +ELLIPSIS
    # The embedded default scene: a dilatant shear box.
    ...
    0
    """
    args = _parser().parse_args(argv)
    _log_to_stderr(getattr(args, "verbose", 0))
    try:
        if args.command == "run":
            return _run(args)
        if args.command == "check":
            return _check(args)
        if args.command == "regular-scene":
            scene = granet.Scene.regular(
                args.nx, args.ny, args.radius, args.jitter, args.seed, args.d
            )
            sys.stdout.write(scene.to_toml())
            return 0
        sys.stdout.write(_core.DEFAULT_SCENE)
        return 0
    except (granet.GranetError, OSError) as e:
        print(f"granet: error: {e}", file=sys.stderr)
        # the core says which errors are bad input, as for the Rust binary; a file this module
        # fails to write counts as one, as the binary's --out does
        return 2 if getattr(e, "bad_input", True) else 1


if __name__ == "__main__":
    sys.exit(main())
