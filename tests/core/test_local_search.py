"""The local factorization (cmlarm.local_search) against a brute force over every configuration of small
codebooks (d = 256): the smallest radius at which a product clears the threshold, every configuration
there, their similarities and order, the neighbourhoods' sizes (rings of even and odd size, linear graphs
at and away from their ends), the admissible callback, the caps and the deadline; and state_steps /
largest_step against a count written here."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import cmlarm


def factor_steps(a, b, m, ring):
    d = abs(a - b)
    return min(d, m - d) if ring else d


def steps(a, b, sizes, ring):
    return sum(factor_steps(x, y, m, r) for x, y, m, r in zip(a, b, sizes, ring))


class Brute:
    """Every configuration of some codebooks with its product's similarity to p, computed here."""

    def __init__(self, books, sizes, ring):
        self.books = [np.asarray(b, np.complex128) for b in books]
        self.sizes, self.ring = list(sizes), list(ring)
        self.configs = np.array(list(itertools.product(*[range(m) for m in sizes])))
        prod = np.ones((len(self.configs), self.books[0].shape[1]), np.complex128)
        for k, b in enumerate(self.books):
            prod *= b[self.configs[:, k]]
        self.products = prod

    def similarity(self, p, acceptance="magnitude"):
        p = np.asarray(p, np.complex128)
        dots = self.products @ np.conj(p)  # p^H q
        scale = np.linalg.norm(p) * np.linalg.norm(self.products, axis=1)
        return (np.abs(dots) if acceptance == "magnitude" else dots.real) / scale

    def steps_from(self, current):
        d = np.abs(self.configs - np.asarray(current))
        sizes, ring = np.array(self.sizes), np.array(self.ring)
        return np.where(ring, np.minimum(d, sizes - d), d).sum(1)


@pytest.fixture(scope="module")
def small():
    """Rings of 10 (even) and 7 states and a linear graph of 9 states, on one encoder (d = 256)."""
    enc = cmlarm.Encoder(d=256, seed=5)
    cmls = [cmlarm.ring_cml(enc, 10), cmlarm.ring_cml(enc, 7), cmlarm.linear_cml(enc, 9, 0.5, 0.0, 3.0)]
    books = [np.asarray(c.states) for c in cmls]
    return enc, cmlarm.Codebooks(books), Brute(books, [10, 7, 9], [True, True, False])


@pytest.fixture(scope="module")
def paper256():
    arm = cmlarm.Arm(cmlarm.preset("paper", d=256))
    books = [np.asarray(arm.cml(k).states) for k in range(3)]
    return arm, Brute(books, [19, 23, 29], [True, True, True])


def check_against_brute(brute, books, p, current, threshold, admissible=None, acceptance="magnitude"):
    cfg = cmlarm.LocalSearchConfig(threshold=threshold, max_radius=64, max_candidates=10 ** 6, acceptance=acceptance)
    r = cmlarm.local_search(books, p, list(current), brute.ring, cfg, admissible)
    sim = brute.similarity(p, acceptance)
    dist = brute.steps_from(current)
    ok = np.ones(len(sim), bool) if admissible is None else np.array([admissible(list(map(int, c))) for c in brute.configs])
    near = 1e-4  # float32 products: a similarity this close to the threshold may fall either way
    clear, maybe = ok & (sim >= threshold + near), ok & (sim >= threshold - near)
    if not maybe.any():
        assert r.radius == -1 and r.accepted == [] and r.exhausted and not r.timed_out
        assert r.scored == len(sim)  # every configuration is within the largest useful radius
        return r
    radius = int(dist[clear].min()) if clear.any() else None
    assert r.radius >= int(dist[maybe].min())
    if radius is not None:
        assert r.radius <= radius
    at = [tuple(c) for c in brute.configs[maybe & (dist == r.radius)]]
    surely = {tuple(c) for c in brute.configs[clear & (dist == r.radius)]}
    got = [tuple(a.indices) for a in r.accepted]
    assert len(set(got)) == len(got) and set(got) <= set(at) and surely <= set(got)
    for a in r.accepted:
        i = int(np.flatnonzero((brute.configs == a.indices).all(1))[0])
        assert a.similarity == pytest.approx(sim[i], abs=1e-4)
        assert a.steps == r.radius == dist[i]
    assert [a.similarity for a in r.accepted] == sorted((a.similarity for a in r.accepted), reverse=True)
    assert r.scored == int(np.sum(dist <= r.radius))  # the whole neighbourhood up to its radius, nothing beyond
    assert r.searched_radius == r.radius and not r.exhausted and not r.timed_out
    scored = dist <= r.radius
    assert r.best.similarity == pytest.approx(sim[scored & ok].max(), abs=1e-4)
    assert tuple(r.best.indices) in {tuple(c) for c in brute.configs[scored & ok]}
    return r


def test_local_search_matches_the_brute_force_on_small_codebooks(small):
    enc, books, brute = small
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(40):
        current = [int(rng.integers(m)) for m in brute.sizes]
        p = enc.encode(rng.uniform(-1.5, 1.5, size=2))
        r = check_against_brute(brute, books, p, current, 0.9)
        found += r.radius >= 0
    assert found >= 20


@pytest.mark.parametrize("threshold", [0.98, 0.99])
def test_local_search_matches_the_brute_force_on_the_paper_arm(paper256, threshold):
    arm, brute = paper256
    rng = np.random.default_rng(11)
    radii = []
    for _ in range(12):
        current = [int(rng.integers(m)) for m in brute.sizes]
        target = arm.end_effector(current) + rng.normal(scale=0.3, size=2)
        r = check_against_brute(brute, arm.codebooks, arm.encoder.encode(target), current, threshold)
        radii.append(r.radius)
    assert max(radii) >= 2


def test_local_search_with_the_real_acceptance(small):
    enc, books, brute = small
    rng = np.random.default_rng(9)
    for _ in range(10):
        current = [int(rng.integers(m)) for m in brute.sizes]
        check_against_brute(brute, books, enc.encode(rng.uniform(-1.5, 1.5, size=2)), current, 0.9, acceptance="real")


def test_the_admissible_callback_is_respected(small):
    enc, books, brute = small
    rng = np.random.default_rng(2)
    asked = []

    def admissible(idx):
        asked.append(tuple(idx))
        return (idx[0] + idx[1] + idx[2]) % 3 != 0

    for _ in range(15):
        current = [int(rng.integers(m)) for m in brute.sizes]
        r = check_against_brute(brute, books, enc.encode(rng.uniform(-1.5, 1.5, size=2)), current, 0.85, admissible)
        assert all(sum(a.indices) % 3 for a in r.accepted)
        assert not r.best.indices or sum(r.best.indices) % 3
    assert asked
    with pytest.raises(TypeError, match="admissible"):
        cmlarm.local_search(books, enc.encode([0.5, 0.5]), [0, 0, 0], brute.ring, cmlarm.LocalSearchConfig(), 3)
    with pytest.raises(TypeError, match="admissible"):
        cmlarm.local_search(books, enc.encode([0.5, 0.5]), [0, 0, 0], brute.ring, cmlarm.LocalSearchConfig(),
                            lambda idx: "yes")


def test_the_current_configuration_is_radius_zero(small):
    enc, books, brute = small
    current = [3, 4, 5]
    i = int(np.flatnonzero((brute.configs == current).all(1))[0])
    r = cmlarm.local_search(books, brute.products[i].astype(np.complex64), current, brute.ring)
    assert r.radius == 0 and r.scored == 1 and [list(a.indices) for a in r.accepted] == [current]
    assert r.accepted[0].similarity == pytest.approx(1.0, abs=1e-5) and r.accepted[0].steps == 0


@pytest.mark.parametrize("current", [[0, 0, 0], [5, 3, 8], [9, 6, 4], [2, 0, 1], [4, 6, 7]])
@pytest.mark.parametrize("max_radius", [0, 1, 2, 3, 5, 64])
def test_each_neighbourhood_holds_every_configuration_within_its_radius_once(small, current, max_radius):
    """A ring of 10 has one state 5 steps away (either way round), a ring of 7 none beyond 3; a linear
    graph stops at its ends (from 0 or 8 it goes one way only). With a threshold nothing clears, the
    search scores exactly the configurations within max_radius, and stops at the largest useful radius."""
    enc, books, brute = small
    p = enc.encode([0.123, -0.456])
    assert brute.similarity(p).max() < 0.999999
    r = cmlarm.local_search(books, p, current, brute.ring,
                            cmlarm.LocalSearchConfig(threshold=1.0, max_radius=max_radius, max_candidates=10 ** 6))
    dist = brute.steps_from(current)
    assert r.scored == int(np.sum(dist <= max_radius))
    useful = sum(m // 2 if ring else max(c, m - 1 - c) for c, m, ring in zip(current, brute.sizes, brute.ring))
    assert r.searched_radius == min(max_radius, useful) == min(max_radius, int(dist.max()))
    assert r.accepted == [] and r.radius == -1 and r.exhausted and not r.timed_out
    sim = brute.similarity(p)
    assert r.best.similarity == pytest.approx(sim[dist <= max_radius].max(), abs=1e-4)
    assert r.best.steps == steps(r.best.indices, current, brute.sizes, brute.ring)


def test_the_candidate_cap_stops_the_search_and_says_so(small):
    enc, books, brute = small
    for cap in (1, 2, 10, 100):
        r = cmlarm.local_search(books, enc.encode([0.123, -0.456]), [0, 0, 8], brute.ring,
                                cmlarm.LocalSearchConfig(threshold=1.0, max_radius=64, max_candidates=cap))
        assert r.scored == cap and r.exhausted and not r.timed_out and r.accepted == []
        assert r.best.indices


def test_a_tiny_deadline_cuts_a_huge_neighbourhood_short():
    books = cmlarm.Codebooks([cmlarm.random_phasors(256, 31, seed=k) for k in range(8)])
    p = cmlarm.random_phasors(256, 1, seed=99)[0]
    r = cmlarm.local_search(books, p, [0] * 8, [True] * 8,
                            cmlarm.LocalSearchConfig(threshold=1.0, max_radius=64, max_candidates=10 ** 6, deadline=1e-4))
    assert r.timed_out and not r.exhausted and r.accepted == [] and r.radius == -1
    assert 0 < r.scored < 10 ** 6
    assert r.best.indices  # the best scored before the deadline


def test_bad_input_names_the_argument(small):
    enc, books, brute = small
    p = enc.encode([0.5, 0.5])

    def call(config=None, current=(1, 2, 3), ring=(True, True, False), target=p):
        return cmlarm.local_search(books, target, list(current), list(ring), config or cmlarm.LocalSearchConfig())

    for field, value in (("threshold", 0.0), ("threshold", 1.5), ("threshold", float("nan")), ("max_candidates", 0),
                         ("max_candidates", 10 ** 6 + 1), ("max_radius", -1), ("max_radius", 65), ("deadline", 0.0),
                         ("deadline", float("nan")), ("deadline", -1.0)):
        with pytest.raises(ValueError, match=f"^{field}"):
            cmlarm.LocalSearchConfig(**{field: value})
    with pytest.raises(ValueError, match="acceptance"):
        cmlarm.LocalSearchConfig(acceptance="cosine")
    with pytest.raises(ValueError, match="^current"):
        call(current=(1, 2))
    with pytest.raises(ValueError, match="^current"):
        call(current=(1, 2, 9))  # the linear graph has 9 states: 0..8
    with pytest.raises(ValueError, match="^current"):
        call(current=(-1, 2, 3))
    with pytest.raises(ValueError, match="^ring"):
        call(ring=(True,))
    with pytest.raises(ValueError, match="^p"):
        call(target=p[:100])
    with pytest.raises(ValueError, match="^p"):
        call(target=np.zeros(256, np.complex64))
    with pytest.raises(ValueError, match="^p"):
        call(target=np.full(256, np.nan, np.complex64))


def test_state_steps_and_largest_step_against_a_count():
    sizes, ring = [10, 7, 9, 2, 12], [True, True, False, True, False]
    rng = np.random.default_rng(0)
    for _ in range(300):
        a = [int(rng.integers(m)) for m in sizes]
        b = [int(rng.integers(m)) for m in sizes]
        per = [factor_steps(x, y, m, r) for x, y, m, r in zip(a, b, sizes, ring)]
        assert cmlarm.state_steps(a, b, sizes, ring) == sum(per) == cmlarm.state_steps(b, a, sizes, ring)
        assert cmlarm.largest_step(a, b, sizes, ring) == max(per)
    assert cmlarm.state_steps([0, 0], [5, 5], [10, 10], [True, True]) == 10  # half way round, either way
    assert cmlarm.state_steps([0, 0], [9, 8], [10, 9], [True, False]) == 1 + 8
    with pytest.raises(ValueError, match="configurations"):
        cmlarm.state_steps([0], [0, 0], [10, 10], [True, True])
    with pytest.raises(ValueError, match="configurations"):
        cmlarm.largest_step([0, 0], [0, 0], [10, 10], [True])


def test_state_steps_refuses_indices_outside_their_factor():
    """state_steps([0], [12], [10], [True]) is -2 today (min(12, 10 - 12)): indices are never checked
    against the sizes (local_search.cpp check_topology checks only the lengths)."""
    accepted = []
    for a, b, sizes in (([0], [12], [10]), ([0], [-3], [10]), ([10], [0], [10]), ([0, 0], [0, 0], [0, 5])):
        for ring in (True, False):
            for f in (cmlarm.state_steps, cmlarm.largest_step):
                try:
                    value = f(a, b, sizes, [ring] * len(sizes))
                except ValueError:
                    continue
                accepted.append(f"{f.__name__}({a}, {b}, {sizes}, ring={ring}) = {value}")
    assert not accepted, accepted
