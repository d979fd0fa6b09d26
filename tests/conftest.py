import math
import os
import signal

import numpy as np
import pytest


@pytest.fixture
def rng():
    """numpy generator for test data (the library's own randomness uses cmlarm.Rng)."""
    return np.random.default_rng(12345)


def _end_effector(lengths, angles):
    if len(angles) == len(lengths) + 1:  # 3D: the base azimuth first, then the arm's plane
        phi, angles = angles[0], angles[1:]
        u = sum(l * math.cos(a) for l, a in zip(lengths, angles))
        v = sum(l * math.sin(a) for l, a in zip(lengths, angles))
        return np.array([u * math.cos(phi), u * math.sin(phi), v])
    return np.array([sum(l * math.cos(a) for l, a in zip(lengths, angles)),
                     sum(l * math.sin(a) for l, a in zip(lengths, angles))])


@pytest.fixture
def end_effector():
    """Forward kinematics written for the tests (not the library's): end_effector(lengths, absolute angles)
    for a 2D arm, or for the 3D arm with the base azimuth first."""
    return _end_effector


@pytest.fixture
def sigint():
    """Python's own Ctrl-C handler for the test: a process started in the background by a shell without job
    control inherits SIGINT as ignored, and then Python installs no handler and `_thread.interrupt_main`
    does nothing (the simulated Ctrl-C of the interrupt tests would never arrive)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


try:  # hypothesis's profiles for every property-based file: "ci" (default) or CMLARM_HYPOTHESIS=thorough, 10x
    from hypothesis import HealthCheck, settings

    _SLOW = [HealthCheck.too_slow, HealthCheck.data_too_large]
    settings.register_profile("ci", max_examples=500, deadline=None, derandomize=True, suppress_health_check=_SLOW)
    settings.register_profile("thorough", max_examples=5000, deadline=None, suppress_health_check=_SLOW)
    settings.load_profile(os.environ.get("CMLARM_HYPOTHESIS", "ci"))
except ImportError:  # the test extra is not installed: the property-based files skip themselves
    pass
