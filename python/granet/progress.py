"""A progress line for long solves: ``Scene.solve(progress=True)``.

The core tells what it does through the ``logging`` logger ``granet`` (each stage, each
interior-point iteration with its gap). While a solve runs with ``progress=True`` those
messages drive a status line on stderr: a tqdm bar when tqdm is installed, else a line
rewritten in place. Messages at the level the ``granet`` logger had before still reach the
application's handlers.
"""

from __future__ import annotations

import logging
import sys
from contextlib import contextmanager
from typing import Any, Iterator, Optional

__all__ = ["progress"]

_WIDTH = 100


class _StatusLine(logging.Handler):
    """Shows the latest message of the core, prefixed by the stage it belongs to."""

    def __init__(self, passed_on: int) -> None:
        super().__init__(logging.DEBUG)
        self.passed_on = passed_on
        self.stage = ""
        self.bar: Optional[Any] = None
        try:
            from tqdm import tqdm  # type: ignore[import-untyped,unused-ignore]

            self.bar = tqdm(total=None, bar_format="[{elapsed}] {desc}", file=sys.stderr,
                            leave=False, dynamic_ncols=True)
        except ImportError:
            pass

    def emit(self, record: logging.LogRecord) -> None:
        message = record.getMessage().splitlines()[0] if record.getMessage() else ""
        if message.endswith(": started"):
            self.stage = message[: -len(": started")]
        text = f"{self.stage}: {message}" if self.stage else message
        if self.bar is not None:
            self.bar.set_description_str(text[:_WIDTH])
        else:
            sys.stderr.write("\r" + text[:_WIDTH].ljust(_WIDTH))
            sys.stderr.flush()
        if record.levelno >= self.passed_on:
            logging.getLogger().handle(record)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        else:
            sys.stderr.write("\r" + " " * _WIDTH + "\r")
            sys.stderr.flush()
        super().close()


@contextmanager
def progress() -> Iterator[None]:
    """Show the core's progress on stderr for the duration of the block.

    Examples
    --------
    >>> import granet
    >>> with progress():
    ...     result = granet.Scene.hex(5, 5, lift=0.01).solve()
    >>> result.status
    <Status.OPTIMAL: 'optimal'>
    """
    logger = logging.getLogger("granet")
    level, propagate = logger.level, logger.propagate
    handler = _StatusLine(logger.getEffectiveLevel())
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG)
    logger.propagate = False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
        logger.propagate = propagate
        handler.close()
