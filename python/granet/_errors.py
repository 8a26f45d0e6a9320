"""The errors and warnings the Python front adds to those of the core."""

from __future__ import annotations

from granet._core import GranetError


class NotComputedError(GranetError, AttributeError):
    """An output the solve did not compute was read: the message says which ``[outputs]`` key
    or :meth:`Scene.solve` argument computes it. A ``ValueError``, and an ``AttributeError`` so
    that ``hasattr`` and ``getattr(result, name, None)`` tell whether it is there."""


class UncertifiedWarning(UserWarning):
    """A solve that asked for a certificate returned an answer without one: the contacts the
    interior point cannot decide are ``"undecided"`` (the message says why)."""
