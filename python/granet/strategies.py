"""Hypothesis strategies for granet scenes (needs the ``hypothesis`` package).

Every strategy draws bounded, finite numbers, so that each scene it makes is valid and its
wall motions are feasible. The families and bounds below are the contract for the Rust
``proptest`` strategies (feature ``proptest``) too, so that both languages draw the same scenes:

- :func:`wall_motions`: the shear box's top-wall translation ``(shear, lift)`` with
  ``lift >= |shear|`` (the side walls move by half of it), which never shortens a contact
  between two walls of the boxes made here;
- :func:`prestress`: ``d`` log-uniform in ``[min_d, max_d]`` and ``delta`` either one number in
  ``[1/2, 1]`` or ``{"uniform": [lo, hi], "seed": s}`` with ``1/2 <= lo <= hi <= 1``;
- :func:`hex_scenes`: jittered hexagonal packings (``nx, ny`` in ``[min_side, max_side]``,
  jitter 0 or in ``[1e-3, max_jitter]`` of a spacing, any 32-bit seed, radius one of 0.1, 0.5,
  1, 10) in a shear box with those wall motions and that pre-stress, both in units of the
  spacing ``2 radius`` (so ``d`` is the drawn value times the spacing); contacts by the
  Delaunay rule.

Examples
--------
A property test to copy (it is also ``examples/python_property_test.py``):

>>> from hypothesis import given, settings
>>> from granet.strategies import hex_scenes
>>> @settings(max_examples=5, deadline=None)
... @given(hex_scenes(max_side=5))
... def test_every_solve_is_optimal(scene):
...     result = scene.solve()
...     assert result.status == "optimal"
...     assert max(result.kkt.primal, result.kkt.dual, result.kkt.complementarity) < 1e-6
...     assert (result.elongation >= -1e-6 * result.radii.mean()).all()
>>> test_every_solve_is_optimal()
"""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

from granet import Scene

__all__ = ["hex_scenes", "prestress", "wall_motions"]


@st.composite
def wall_motions(draw: st.DrawFn, max_motion: float = 0.05) -> tuple[float, float]:
    """The top wall's translation ``(shear, lift)`` with ``0 < lift <= max_motion`` and
    ``|shear| <= lift``, in units of the spacing.

    Examples
    --------
    >>> from hypothesis import find
    >>> shear, lift = find(wall_motions(), lambda m: m[0] < 0)
    >>> abs(shear) <= lift
    True
    """
    lift = draw(st.floats(max_motion * 1e-3, max_motion, allow_nan=False, allow_infinity=False))
    ratio = draw(st.floats(-1.0, 1.0, allow_nan=False))
    return ratio * lift, lift


@st.composite
def prestress(
    draw: st.DrawFn, min_d: float = 1e2, max_d: float = 1e8
) -> tuple[float, Any]:
    """``(d, delta)``: ``d`` log-uniform in ``[min_d, max_d]``; ``delta`` one number in
    ``[1/2, 1]`` or ``{"uniform": [lo, hi], "seed": s}``.

    Examples
    --------
    >>> from hypothesis import find
    >>> d, delta = find(prestress(), lambda p: isinstance(p[1], dict))
    >>> 1e2 <= d <= 1e8 and 0.5 <= delta["uniform"][0] <= delta["uniform"][1] <= 1
    True
    """
    import math

    exponent = draw(st.floats(math.log10(min_d), math.log10(max_d), allow_nan=False))
    d = 10.0**exponent
    if draw(st.booleans()):
        return d, draw(st.floats(0.5, 1.0, allow_nan=False))
    lo = draw(st.floats(0.5, 1.0, allow_nan=False))
    hi = draw(st.floats(lo, 1.0, allow_nan=False))
    seed = draw(st.integers(0, 2**32 - 1))
    return d, {"uniform": [lo, hi], "seed": seed}


@st.composite
def hex_scenes(
    draw: st.DrawFn,
    min_side: int = 3,
    max_side: int = 8,
    max_jitter: float = 0.1,
    min_d: float = 1e2,
    max_d: float = 1e8,
    tolerance: float = 1e-8,
) -> Scene:
    """Jittered hexagonal packings in a feasible shear box (see the module docs).

    Parameters
    ----------
    min_side, max_side : int
        Bounds of ``nx`` and ``ny`` (``min_side >= 3`` leaves interior disks).
    max_jitter : float
        The largest centre jitter as a fraction of the spacing. Up to 0.1 the
        ``lift >= |shear|`` walls stay feasible (none of 1,500 random boxes of 3..12 disks a
        side with ``shear = +-lift`` failed); at 0.2, 2.5% make walls interpenetrate.
    min_d, max_d : float
        Bounds of the pre-stress scale ``d``.
    tolerance : float
        The solver tolerance of the scenes.

    Examples
    --------
    >>> from hypothesis import find
    >>> scene = find(hex_scenes(), lambda s: True)
    >>> scene.solve().status
    <Status.OPTIMAL: 'optimal'>
    """
    if min_side < 3:
        raise ValueError(f"min_side: {min_side} leaves no interior disk; use at least 3")
    nx = draw(st.integers(min_side, max_side))
    ny = draw(st.integers(min_side, max_side))
    radius = draw(st.sampled_from([0.1, 0.5, 1.0, 10.0]))
    # no jitter, or at least 1e-3: tinier jitter only adds rounding noise to the lattice
    jitter = draw(st.one_of(st.just(0.0), st.floats(min(1e-3, max_jitter), max_jitter)))
    seed = draw(st.integers(0, 2**32 - 1))
    shear, lift = draw(wall_motions())
    d, delta = draw(prestress(min_d, max_d))
    spacing = 2.0 * radius
    return Scene.hex(
        nx,
        ny,
        radius=radius,
        jitter=jitter,
        seed=seed,
        shear=shear * spacing,
        lift=lift * spacing,
        d=d * spacing,
        delta=delta,
        solve={"tolerance": tolerance},
    )
