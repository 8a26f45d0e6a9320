"""A progress line for long solves: ``Scene.solve(progress=True)``.

The core tells what it does through the ``logging`` logger ``granet`` (each stage, each
interior-point iteration with its gap). While a solve runs with ``progress=True`` those
messages drive a status line on stderr, drawn once the solve has run for a second: a tqdm bar
when tqdm is installed, else a line rewritten in place. Messages at the level the ``granet`` logger had before still reach the
application's handlers, when it has any.
"""

from __future__ import annotations

import logging
import sys
import time
from contextlib import contextmanager
from typing import Any, Iterator, Optional

__all__ = ["progress"]

_WIDTH = 100
_QUIET_START = 1.0
"""Seconds a solve runs before the status line appears."""


class _StatusLine(logging.Handler):
    """Shows the latest message of the core, prefixed by the stage it belongs to."""

    def __init__(self, passed_on: int) -> None:
        super().__init__(logging.DEBUG)
        self.passed_on = passed_on
        self.stage = ""
        self.started = time.monotonic()
        self.drawn = False
        self.bar: Optional[Any] = None

    def _draw(self, text: str) -> None:
        if not self.drawn:
            self.drawn = True
            try:
                from tqdm import tqdm  # type: ignore[import-untyped,unused-ignore]

                self.bar = tqdm(total=None, bar_format="[{elapsed}] {desc}", file=sys.stderr,
                                leave=False)
            except ImportError:
                pass
        if self.bar is not None:
            self.bar.set_description_str(text[:_WIDTH])
        else:
            sys.stderr.write("\r" + text[:_WIDTH].ljust(_WIDTH))
            sys.stderr.flush()

    def emit(self, record: logging.LogRecord) -> None:
        message = record.getMessage().splitlines()[0] if record.getMessage() else ""
        if message.endswith(": started"):
            self.stage = message[: -len(": started")]
        elif message.startswith(f"{self.stage}: done in "):
            self.stage = ""
        if time.monotonic() - self.started >= _QUIET_START:
            self._draw(f"{self.stage} · {message}" if self.stage else message)
        root = logging.getLogger()
        if record.levelno >= self.passed_on and root.handlers:
            root.handle(record)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.drawn:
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
