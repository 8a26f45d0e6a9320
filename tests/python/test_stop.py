"""Stopping a solve: ``time_limit`` and Ctrl-C (KeyboardInterrupt)."""

from __future__ import annotations

import _thread
import signal
import threading

import pytest

import granet


def test_a_time_limit_returns_the_best_answer_so_far_uncertified() -> None:
    scene = granet.Scene.hex(40, 40, jitter=0.05, shear=0.05, lift=0.05)
    with pytest.warns(granet.UncertifiedWarning, match="stopped"):
        result = scene.solve(time_limit=1e-6)
    assert result.status is granet.Status.TIME_LIMIT
    certificate = result.solver.certificate
    assert not certificate.verified and certificate.reason is granet.Reason.STOPPED
    assert result.displacements.shape == (1600, 2)


def test_a_negative_time_limit_is_bad_input() -> None:
    with pytest.raises(ValueError, match="solve.time_limit"):
        granet.Scene.default().solve(time_limit=-1.0)


def test_ctrl_c_interrupts_a_long_solve() -> None:
    scene = granet.Scene.hex(200, 200, jitter=0.05, shear=0.05, lift=0.05)
    # Python's own Ctrl-C handler, whatever an earlier test installed.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            scene.solve()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # The interpreter goes on as usual afterwards.
    assert granet.Scene.default().solve().status is granet.Status.OPTIMAL
