"""Ctrl-C stops long C++ work promptly (KeyboardInterrupt), and the counts that bound work are limited.

How promptly is judged against the machine's own pace, measured in the same run: a smaller piece of the same
work is timed uninterrupted (the unit), and the interrupted call must stop within a quarter of the units the
whole call would take (at 0.3 s, plus that quarter). A Ctrl-C that was not honoured takes all of them; a slow build
(ASan) or a loaded machine slows the unit as much as the call."""

import _thread
import threading
import time

import numpy as np
import pytest

import cmlarm


#: The share of the whole call's work within which an interrupted call must have stopped.
SHARE = 0.25
#: When the Ctrl-C comes, in seconds from the start of the call.
DELAY = 0.3


def seconds(call) -> float:
    t0 = time.perf_counter()
    call()
    return time.perf_counter() - t0


def interrupted_after(call, delay=0.3):
    """Runs call() with a simulated Ctrl-C after `delay` seconds; returns the seconds until it stopped."""
    timer = threading.Timer(delay, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.perf_counter() - t0


def test_ctrl_c_stops_the_exhaustive_scan(sigint):
    exhaustive = cmlarm.FactorizeConfig(method="exhaustive")
    small = cmlarm.Arm(cmlarm.preset("ring4", d=1024))  # 19 * 23 * 29 * 31 = 392,863 configurations: the unit
    unit = seconds(lambda: cmlarm.factorize(small.codebooks, small.encoder.encode([1.0, 0.5]), exhaustive))
    arm = cmlarm.Arm(cmlarm.preset("ring5", d=1024))  # 14.5 million configurations: 37 units
    p = arm.encoder.encode([1.0, 0.5])
    units = arm.spec.segments[4].states
    assert interrupted_after(lambda: cmlarm.factorize(arm.codebooks, p, exhaustive), DELAY) < DELAY + SHARE * units * unit


def test_ctrl_c_stops_many_initializations(sigint):
    books = cmlarm.Codebooks([cmlarm.random_phasors(2048, 50, seed=k) for k in range(4)])
    p = cmlarm.random_phasors(2048, seed=9)  # no exact product: every initialization fails
    cfg = cmlarm.FactorizeConfig(threshold=0.99, threshold_floor=0.99)
    unit = seconds(lambda: cmlarm.factorize_solutions(books, p, 8, cfg))  # 8 initializations
    stopped = interrupted_after(lambda: cmlarm.factorize_solutions(books, p, 1_000_000, cfg), DELAY)
    assert stopped < DELAY + 100 * unit  # 800 initializations: the whole call is 125,000 units


def test_work_after_an_interrupt_is_normal():
    books = cmlarm.Codebooks([cmlarm.random_phasors(256, 5, seed=k) for k in range(2)])
    truth = books.product([3, 1])
    assert cmlarm.factorize(books, truth).indices == [3, 1]


@pytest.mark.parametrize("kw, name", [({"max_iterations": 10 ** 9}, "max_iterations"),
                                      ({"max_inits": 10 ** 9}, "max_inits")])
def test_counts_are_bounded(kw, name):
    with pytest.raises(ValueError, match=f"^{name}: is 1000000000; must be in 1..1000000"):
        cmlarm.FactorizeConfig(**kw)


def test_dimension_and_sizes_are_bounded():
    with pytest.raises(ValueError, match="^d: is 2097152; must be in 1..1048576"):
        cmlarm.Encoder(d=2 ** 21)
    with pytest.raises(ValueError, match="^n: "):
        cmlarm.random_phasors(2 ** 20, 1024)
    books = cmlarm.Codebooks([cmlarm.random_phasors(64, 3, seed=k) for k in range(2)])
    with pytest.raises(ValueError, match="^inits: "):
        cmlarm.factorize_solutions(books, books.product([0, 1]), 10 ** 7)
    assert np.isfinite(cmlarm.random_phasors(2 ** 20)).all()
