"""Property-based tests (hypothesis): generated arms, targets, arrays and settings, hostile ones included.
Every call either returns a result that passes invariants checked here, with kinematics of the tests' own,
or raises ValueError / TypeError whose message starts with the argument's name.

Examples per run: the "ci" profile (default) runs 2,000 in all; CMLARM_HYPOTHESIS=thorough runs 10x more.
"""

import math
import re

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import event, given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import cmlarm  # noqa: E402

# the profiles ("ci", "thorough": CMLARM_HYPOTHESIS) are conftest.py's

# Hostile inputs on purpose: huge complex128 values cast to complex64 (the library then refuses the infinities).
pytestmark = pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")

NAMED = re.compile(r"^[A-Za-z_][A-Za-z0-9_\[\]\.]*: ")

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
anything = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.floats(min_value=-1e-300, max_value=1e-300)


def named_error(err: Exception) -> bool:
    """A ValueError / TypeError naming its argument (recorded as an outcome class for the statistics)."""
    ok = isinstance(err, (ValueError, TypeError)) and bool(NAMED.match(str(err)))
    event(f"refused: {type(err).__name__} {str(err).split(':')[0]}")
    return ok


@st.composite
def segments(draw):
    ring = draw(st.booleans())
    states = draw(st.integers(min_value=1, max_value=40))
    length = draw(st.floats(min_value=0.05, max_value=3.0))
    if ring:
        return cmlarm.Segment(length=length, states=states)
    start = draw(st.floats(min_value=-7.0, max_value=7.0))
    span = draw(st.floats(min_value=0.05, max_value=6.0))
    return cmlarm.Segment(length=length, states=states, ring=False, start=start, span=span)


@st.composite
def arm_specs(draw):
    segs = draw(st.lists(segments(), min_size=1, max_size=4))
    return cmlarm.ArmSpec(segs, d=draw(st.sampled_from([64, 128])), seed=draw(st.integers(0, 2 ** 32)),
                          constrained=draw(st.booleans()))


def end_effector(lengths, angles):
    return np.array([sum(l * math.cos(a) for l, a in zip(lengths, angles)),
                     sum(l * math.sin(a) for l, a in zip(lengths, angles))])


@given(arm_specs(), st.tuples(finite, finite))
def test_reach_any_arm_any_target(spec, target):
    try:
        arm = cmlarm.Arm(spec)
        ctl = cmlarm.Controller(arm, cmlarm.ReachConfig(retries=0))
    except (ValueError, TypeError) as err:
        assert named_error(err), err
        return
    try:
        r = ctl.reach(np.array(target))
    except (ValueError, TypeError) as err:
        assert named_error(err), err
        return
    sizes = arm.sizes
    event(f"reach: {r.status}")
    assert r.status in list(cmlarm.ReachStatus.__members__.values())
    assert all(0 <= i < m for i, m in zip(r.indices, sizes))
    ee = end_effector(arm.lengths, arm.angles(r.indices))
    assert np.allclose(ee, r.end_effector, atol=1e-9)
    assert math.isfinite(r.displacement)
    assert r.displacement == pytest.approx(math.hypot(*(ee - np.array(target))), rel=1e-9, abs=1e-9)
    traj = [list(x) for x in r.trajectory]
    assert traj[0] == list(r.start) and traj[-1] == list(r.indices)
    for a, b in zip(traj, traj[1:]):  # each step moves each segment at most one state along its graph
        for k, (i, j) in enumerate(zip(a, b)):
            m, ring = sizes[k], spec.segments[k].ring
            step = min((i - j) % m, (j - i) % m) if ring else abs(i - j)
            assert step <= 1
    if spec.constrained:
        assert all(arm.valid(x) for x in traj)
    assert r.success == (r.status == cmlarm.ReachStatus.reached)


arrays = st.one_of(
    st.lists(anything, min_size=0, max_size=6).map(lambda v: np.array(v, dtype=float)),
    st.lists(st.integers(-10, 10), min_size=1, max_size=6).map(np.array),
    st.lists(st.booleans(), min_size=1, max_size=6).map(np.array),
    st.lists(st.text(max_size=3), min_size=1, max_size=6).map(np.array),
    st.just(np.array([object(), 1], dtype=object)),
    st.lists(anything, min_size=1, max_size=8).map(lambda v: np.array(v, float).reshape(-1, 1)),
)


@given(arrays, st.integers(1, 64), st.floats(min_value=1e-3, max_value=1e3))
def test_encode_any_points(points, d, bandwidth):
    enc = cmlarm.Encoder(d=d, axes=1, bandwidth=bandwidth)
    try:
        out = enc.encode(points)
    except (ValueError, TypeError) as err:
        assert named_error(err), err
        return
    event("encoded")
    assert np.all(np.isfinite(out)) and np.allclose(np.abs(out), 1.0, atol=1e-5)


complex_arrays = st.one_of(
    st.lists(st.complex_numbers(allow_nan=True, allow_infinity=True), min_size=0, max_size=16).map(
        lambda v: np.array(v, dtype=np.complex64)),
    st.lists(st.complex_numbers(max_magnitude=1e30), min_size=8, max_size=8).map(lambda v: np.array(v, np.complex128)),
    arrays,
)


@given(complex_arrays, complex_arrays)
def test_similarity_any_vectors(a, b):
    try:
        s = cmlarm.similarity(a, b)
    except (ValueError, TypeError) as err:
        assert named_error(err), err
        return
    event("similarity computed")
    ref = float(np.real(np.vdot(a.astype(np.complex128), b.astype(np.complex128)))) / a.size  # Re(a^H b) / d
    assert math.isfinite(s) and abs(s - ref) <= 1e-4 * (1.0 + abs(ref))


@given(st.lists(st.integers(2, 12), min_size=1, max_size=3), st.integers(0, 2 ** 32), complex_arrays,
       st.sampled_from(["resonator", "hopfield", "exhaustive"]), st.integers(1, 16))
def test_factorize_any_target(sizes, seed, target, method, parallel):
    d = 32
    books = cmlarm.Codebooks([cmlarm.random_phasors(d, m, seed=seed + k) for k, m in enumerate(sizes)])
    candidates = [target]
    if target.shape == (8,):
        candidates.append(np.tile(target, 4))  # the right length, any values
    cfg = cmlarm.FactorizeConfig(method=method, seed=seed, max_inits=3, max_iterations=20, parallel=parallel,
                                 threshold=0.99, threshold_floor=0.9)
    for p in candidates:
        try:
            r = cmlarm.factorize(books, p, cfg)
        except (ValueError, TypeError) as err:
            assert named_error(err), err
            continue
        event(f"factorized: {'converged' if r.converged else 'not converged'}")
        assert len(r.indices) == len(sizes) and all(0 <= i < m for i, m in zip(r.indices, sizes))
        assert math.isfinite(r.similarity) and -1e-5 <= r.similarity <= 1.0 + 1e-5
        if r.converged:
            assert r.similarity >= r.threshold - 1e-9
