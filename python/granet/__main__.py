"""``python -m granet``: the ``granet`` command line, parsed and run by the Rust core.

Every subcommand, flag, output and exit status is the binary's (``python -m granet --help``);
``-v`` messages go through the ``logging`` logger ``granet`` to stderr. Two more subcommands
live here because they need Python and Dask (``pip install granet[dask]``):
``python -m granet sweep GRID.toml --out results.parquet`` runs a parameter sweep
(:mod:`granet.sweeps`), and ``python -m granet campaign fuzz|stress ...`` runs the
``granet fuzz`` or ``granet stress`` campaign with its cases on Dask (:mod:`granet.campaigns`);
``python -m granet --help`` lists them after the binary's commands.
"""

from __future__ import annotations

import logging
import signal
import sys
from contextlib import ExitStack
from typing import Optional, Sequence

from granet import _core


class _SecondsFormatter(logging.Formatter):
    """Each message with the seconds since the start, as the binary prints them."""

    def format(self, record: logging.LogRecord) -> str:
        return f"[{record.relativeCreated / 1000.0:9.2f} s] {record.getMessage()}"


_STATUS_LINE: list[ExitStack] = []

PYTHON_COMMANDS = (
    ("sweep", "Solve every scene of a parameter grid on a Dask cluster into Parquet "
              "(docs/sweeps.md; needs granet[dask])"),
    ("campaign", "Run the granet fuzz or granet stress campaign with its cases on Dask "
                 "(docs/campaigns.md; needs granet[dask])"),
)
"""The subcommands that only ``python -m granet`` has, as its help lists them."""


def _python_commands() -> str:
    width = max(len(name) for name, _ in PYTHON_COMMANDS)
    lines = [f"  {name:<{width}}  {about}" for name, about in PYTHON_COMMANDS]
    return "\nCommands of python -m granet:\n" + "\n".join(lines) + "\n"


def _log_to_stderr(verbose: int, progress: bool) -> None:
    """Sends the core's messages to stderr at the level ``-v`` asked for (none without it), and
    shows the progress line on a terminal when the command allows it."""
    if progress and sys.stderr.isatty():
        from granet.progress import progress as status_line

        stack = ExitStack()
        stack.enter_context(status_line())
        _STATUS_LINE.append(stack)
    if verbose <= 0:
        return
    level = logging.INFO if verbose == 1 else logging.DEBUG
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_SecondsFormatter())
    handler.setLevel(level)
    logger = logging.getLogger("granet")
    logger.addHandler(handler)
    if logger.level == logging.NOTSET or logger.level > level:
        logger.setLevel(level)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line on `argv` (default: ``sys.argv[1:]``) and return the exit status.

    The core writes to the process's stdout and stderr directly.

    Examples
    --------
    >>> main(["regular-scene", "2", "3"])
    2
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if args[:1] == ["help"] and args[1:2] in (["sweep"], ["campaign"]):
        args = [args[1], "--help"]
    if args[:1] == ["sweep"]:
        from granet.sweeps import main as sweep

        return sweep(args[1:])
    if args[:1] == ["campaign"]:
        from granet.campaigns import main as campaign

        return campaign(args[1:])
    sys.stdout.flush()
    # The command line prints the warnings itself; logging's fallback would print them again.
    logger = logging.getLogger("granet")
    if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
        logger.addHandler(logging.NullHandler())
    # Ctrl-C stops a long solve at once, as it does the binary.
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        status = int(
            _core.cli_main(["granet", *args], [sys.executable, "-m", "granet"], _log_to_stderr)
        )
        if args in ([], ["-h"], ["--help"], ["help"]):  # the top-level help
            stream = sys.stdout if status == 0 else sys.stderr
            stream.write(_python_commands())
            stream.flush()
        return status
    finally:
        while _STATUS_LINE:
            _STATUS_LINE.pop().close()


if __name__ == "__main__":
    sys.exit(main())
