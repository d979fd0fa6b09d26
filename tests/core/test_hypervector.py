import numpy as np
import pytest

import cmlarm

MASK = (1 << 64) - 1


def _splitmix64(state):
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return state, z ^ (z >> 31)


def _rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & MASK


def _xoshiro_reference(seed, n):
    """An independent xoshiro256** (Blackman and Vigna) seeded by SplitMix64."""
    s, st = [], seed
    for _ in range(4):
        st, v = _splitmix64(st)
        s.append(v)
    out = []
    for _ in range(n):
        out.append((_rotl((s[1] * 5) & MASK, 7) * 9) & MASK)
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl(s[3], 45)
    return out


@pytest.mark.parametrize("seed", [0, 1, 42, 2**63 + 5])
def test_rng_is_xoshiro256starstar(seed):
    r = cmlarm.Rng(seed)
    assert [r.next_u64() for _ in range(50)] == _xoshiro_reference(seed, 50)


def test_rng_uniform_is_top_53_bits():
    ref = _xoshiro_reference(9, 10)
    r = cmlarm.Rng(9)
    assert [r.uniform() for _ in range(10)] == [(v >> 11) * 2.0**-53 for v in ref]


def test_random_phasors_are_the_generators_phases():
    p = cmlarm.random_phasors(16, 2, seed=3, dtype=np.complex128)
    r = cmlarm.Rng(3)
    u = np.array([r.uniform() for _ in range(32)]).reshape(2, 16)
    np.testing.assert_allclose(p, np.exp(2j * np.pi * u), atol=1e-15)
    assert p.shape == (2, 16) and p.dtype == np.complex128
    one = cmlarm.random_phasors(16, seed=3)
    assert one.shape == (16,) and one.dtype == np.complex64
    np.testing.assert_allclose(one, p[0], atol=1e-6)


def test_same_seed_same_vectors():
    a = cmlarm.random_phasors(1024, 3, seed=11)
    b = cmlarm.random_phasors(1024, 3, seed=11)
    c = cmlarm.random_phasors(1024, 3, seed=12)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_bind_unbind_recovers_factor():
    a, b = cmlarm.random_phasors(1024, 2, seed=1)
    p = cmlarm.bind(a, b)
    np.testing.assert_allclose(p, a * b, rtol=1e-6)
    back = cmlarm.unbind(p, a)
    np.testing.assert_allclose(back, b, atol=1e-5)
    assert cmlarm.similarity(back, b) == pytest.approx(1.0, abs=1e-5)
    assert abs(cmlarm.similarity(p, a)) < 0.1


def test_bind_batches_and_promotes():
    m = cmlarm.random_phasors(64, 5, seed=2)
    n = cmlarm.random_phasors(64, 5, seed=3, dtype=np.complex128)
    out = cmlarm.bind(m, n)
    assert out.shape == (5, 64) and out.dtype == np.complex128
    np.testing.assert_allclose(out, m.astype(np.complex128) * n, rtol=1e-6)


def test_bundle_is_similar_to_parts():
    m = cmlarm.random_phasors(1024, 4, seed=5)
    q = cmlarm.bundle(m[:3])
    np.testing.assert_allclose(q, m[:3].sum(axis=0), rtol=1e-5, atol=1e-5)
    s = cmlarm.similarity_all(q, m)
    assert np.all(np.abs(s[:3] - 1.0) < 0.15) and abs(s[3]) < 0.15


def test_normalize_zero_gets_phase_zero():
    a = np.array([3 + 4j, 0, -2], dtype=np.complex64)
    np.testing.assert_allclose(cmlarm.normalize(a), [0.6 + 0.8j, 1, -1], atol=1e-7)
    assert not np.isnan(cmlarm.normalize(np.zeros(5, np.complex64))).any()


def test_similarity_definitions():
    a = cmlarm.random_phasors(512, seed=7, dtype=np.complex128)
    rot = a * np.exp(1j * 2.0)
    assert cmlarm.similarity(a, rot) == pytest.approx(np.cos(2.0), abs=1e-12)
    assert cmlarm.similarity(a, rot) == pytest.approx(np.real(np.vdot(a, rot)) / 512, abs=1e-12)
    assert cmlarm.similarity_magnitude(a, rot) == pytest.approx(1.0, abs=1e-12)
    assert cmlarm.similarity(a, -a) == pytest.approx(-1.0)
    m = cmlarm.random_phasors(512, 6, seed=8, dtype=np.complex128)
    np.testing.assert_allclose(cmlarm.similarity_all(a, m), np.real(m.conj() @ a) / 512, atol=1e-12)
    np.testing.assert_allclose(cmlarm.similarity_all(a, m, magnitude=True), np.abs(m.conj() @ a) / 512, atol=1e-12)


def test_random_vectors_pseudo_orthogonal():
    m = cmlarm.random_phasors(1024, 80, seed=13)
    s = np.real(m.conj() @ m.T) / 1024
    off = np.abs(s[np.triu_indices(80, 1)])
    assert np.mean(off < 0.05) > 0.95
    assert off.max() < 0.15


def test_cleanup_match_and_no_match():
    m = cmlarm.random_phasors(1024, 10, seed=4)
    noise = cmlarm.random_phasors(1024, seed=99)
    hit = cmlarm.cleanup(m[6] + noise, m, 0.3)
    assert hit.found and hit.index == 6 and bool(hit)
    miss = cmlarm.cleanup(noise, m, 0.3)
    assert not miss.found and miss.similarity < 0.3
    # magnitude cleanup finds a phase-rotated vector that the real part misses
    rot = m[2] * np.exp(1j * np.pi * 0.6).astype(np.complex64)
    assert not cmlarm.cleanup(rot, m, 0.9).found
    assert cmlarm.cleanup(rot, m, 0.9, magnitude=True).index == 2


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cmlarm.random_phasors(0), "d"),
        (lambda: cmlarm.random_phasors(4, 0), "n"),
        (lambda: cmlarm.random_phasors(4, dtype="float32"), "dtype"),
        (lambda: cmlarm.random_phasors(4, dtype="nonsense"), "dtype"),
        (lambda: cmlarm.bind(np.ones(4, np.complex64), np.ones(5, np.complex64)), "b"),
        (lambda: cmlarm.bind(np.ones(4), np.ones(4, np.complex64)), "a"),
        (lambda: cmlarm.unbind(np.ones(4, np.complex64), np.ones((2, 4), np.complex64)), "a"),
        (lambda: cmlarm.bundle(np.ones((0, 4), np.complex64)), "vectors"),
        (lambda: cmlarm.similarity(np.ones(4, np.complex64), np.ones(3, np.complex64)), "b"),
        (lambda: cmlarm.similarity(np.ones((2, 4), np.complex64), np.ones(4, np.complex64)), "a"),
        (lambda: cmlarm.similarity(np.ones(0, np.complex64), np.ones(0, np.complex64)), "a"),
        (lambda: cmlarm.similarity_all(np.ones(3, np.complex64), np.ones((2, 4), np.complex64)), "query"),
        (lambda: cmlarm.cleanup(np.full(4, np.nan, np.complex64), np.ones((2, 4), np.complex64), 0.5), "query"),
        (lambda: cmlarm.cleanup(np.ones(4, np.complex64), np.ones((2, 4), np.complex64), float("nan")), "threshold"),
        (lambda: cmlarm.normalize(np.ones((2, 2, 2), np.complex64)), "a"),
        (lambda: cmlarm.Rng(1).below(0), "n"),
        (lambda: cmlarm.similarity(np.ones(4, np.complex64), np.full(4, np.nan, np.complex64)), "b"),
        (lambda: cmlarm.similarity_magnitude(np.full(4, np.inf, np.complex64), np.ones(4, np.complex64)), "a"),
        (lambda: cmlarm.similarity_all(np.ones(4, np.complex64), np.full((2, 4), np.nan, np.complex64)), "vectors"),
        (lambda: cmlarm.cleanup(np.ones(4, np.complex64), np.stack([np.full(4, np.nan), np.ones(4)]).astype(np.complex64), 0.5),
         "vectors"),
        (lambda: cmlarm.normalize(np.full(4, np.nan, np.complex64)), "a"),
    ],
)
def test_bad_input_names_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        call()


def test_normalize_survives_overflow_and_underflow():
    """|z|^2 overflows at 1e30 and underflows at 1e-30 in float32: the phase must survive both."""
    z = np.array([1e30 + 1e30j, 3e-30 - 4e-30j, 0, 2 + 0j], np.complex64)
    out = cmlarm.normalize(z)
    np.testing.assert_allclose(out, [np.exp(1j * np.pi / 4), 0.6 - 0.8j, 1, 1], atol=1e-6)


@pytest.mark.parametrize("call, name", [
    (lambda: cmlarm.Encoder(8, seed=-1), "seed"),
    (lambda: cmlarm.Encoder(8, seed=2 ** 64), "seed"),
    (lambda: cmlarm.Encoder(2 ** 63), "d"),
    (lambda: cmlarm.Encoder(8.0), "d"),
    (lambda: cmlarm.Encoder(True), "d"),
    (lambda: cmlarm.Rng(-5), "seed"),
    (lambda: cmlarm.random_phasors(4, 2.5), "n"),
    (lambda: cmlarm.random_phasors("4"), "d"),
    (lambda: cmlarm.ring_cml(cmlarm.Encoder(8), 2 ** 70), "m"),
    (lambda: cmlarm.circular_cml(8, 3, seed=-1), "seed"),
    (lambda: cmlarm.ring_cml(cmlarm.Encoder(8), 5).plan(2 ** 63, 3), "start"),
    (lambda: cmlarm.FactorizeConfig(seed=-1), "seed"),
    (lambda: cmlarm.FactorizeConfig(parallel=1.5), "parallel"),
    (lambda: cmlarm.preset("paper", d=0), "d"),
    (lambda: cmlarm.ArmSpec([cmlarm.Segment(states=3)], seed=-2), "seed"),
    (lambda: cmlarm.Segment(states=2 ** 40), "states"),
])
def test_integer_arguments_name_themselves(call, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        call()


def test_numpy_integers_are_integers():
    cml = cmlarm.ring_cml(cmlarm.Encoder(64, seed=np.uint8(3)), np.int32(7))
    assert cml.plan(np.int64(0), np.int64(3)).steps == 3
    assert cmlarm.Encoder(np.int64(16)).d == 16


def test_threads_and_admissible_are_checked():
    books = cmlarm.Codebooks([cmlarm.random_phasors(16, 3, seed=k) for k in range(2)])
    p = books.product([1, 2])
    with pytest.raises(ValueError, match="^threads: "):
        cmlarm.factorize_batch(books, np.stack([p]), threads=-1)
    with pytest.raises(TypeError, match="^admissible: must return a bool, got 'x'"):
        cmlarm.factorize(books, p, admissible=lambda idx: "x")
    with pytest.raises(TypeError, match="^admissible: must be callable"):
        cmlarm.factorize(books, p, admissible=3)
    assert cmlarm.factorize(books, p, admissible=lambda idx: np.bool_(True)).indices == [1, 2]
