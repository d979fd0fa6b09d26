import numpy as np
import pytest

import cmlarm


def expected_kernel(delta, bandwidth=1.0):
    """E[exp(j 2 pi U . delta / L)] for U ~ U[0, 1)^k: product of (e^{jw} - 1) / (jw), real part."""
    k = 1.0 + 0j
    for dk in delta:
        w = 2 * np.pi * dk / bandwidth
        if w != 0:
            k *= (np.exp(1j * w) - 1) / (1j * w)
    return k.real


def test_encoding_is_additive_in_exponent():
    enc = cmlarm.Encoder(d=1024, seed=3)
    p = enc.encode([0.3, -1.1]) * enc.encode([1.2, 2.0])
    np.testing.assert_allclose(p, enc.encode([1.5, 0.9]), atol=1e-5)


def test_equation_9():
    enc = cmlarm.Encoder(seed=8)
    e = lambda a, b: enc.encode([a, b], dtype=np.complex128)
    np.testing.assert_allclose(e(3, 4), e(1, 2.2) * e(2, 1.8), atol=1e-9)
    np.testing.assert_allclose(e(3, 4), e(5, 5) * np.conj(e(2, 1)), atol=1e-9)


def test_encoding_matches_definition():
    enc = cmlarm.Encoder(d=256, seed=5, bandwidth=0.5)
    u = enc.phases
    assert u.shape == (2, 256) and (u >= 0).all() and (u < 1).all()
    pt = np.array([0.7, -0.2])
    np.testing.assert_allclose(
        enc.encode(pt, dtype=np.complex128), np.exp(2j * np.pi * (pt @ u) / 0.5), atol=1e-12
    )
    bases = enc.bases()
    assert bases.shape == (2, 256)
    np.testing.assert_allclose(bases, np.exp(2j * np.pi * u), atol=1e-6)


def test_batch_shapes_no_python_loop_semantics():
    enc = cmlarm.Encoder(d=128, seed=1)
    pts = np.random.default_rng(0).uniform(-3, 3, size=(50, 2))
    out = enc.encode(pts)
    assert out.shape == (50, 128) and out.dtype == np.complex64 and out.flags.c_contiguous
    for i in (0, 17, 49):
        np.testing.assert_array_equal(out[i], enc.encode(pts[i]))
    assert enc.encode(pts.astype(np.float32)).shape == (50, 128)
    assert enc.encode(pts[:, ::-1].copy()).shape == (50, 128)  # any layout is accepted
    assert enc.encode(np.array([[1, 2]])).shape == (1, 128)  # integer coordinates


def test_3d_encoder():
    enc = cmlarm.Encoder(d=256, axes=3, seed=2)
    assert enc.axes == 3
    np.testing.assert_allclose(enc.encode([1, 2, 3]), enc.encode([1, 0, 0]) * enc.encode([0, 2, 3]), atol=1e-5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_similarity_follows_uniform_kernel(seed):
    enc = cmlarm.Encoder(d=1024, seed=seed)
    deltas = np.array([[dx, dy] for dx in (0, 0.05, 0.1, 0.2, 0.35, 0.5, 0.8) for dy in (0, 0.1, 0.25)])
    base = np.array([0.4, -0.7])
    p0 = enc.encode(base)
    sims = cmlarm.similarity_all(p0, enc.encode(base + deltas))
    expected = np.array([expected_kernel(d) for d in deltas])
    np.testing.assert_allclose([enc.kernel(d) for d in deltas], expected, atol=1e-12)
    assert np.max(np.abs(sims - expected)) < 4 / np.sqrt(1024)


def test_same_seed_same_bases():
    assert np.array_equal(cmlarm.Encoder(64, seed=5).phases, cmlarm.Encoder(64, seed=5).phases)
    assert not np.array_equal(cmlarm.Encoder(64, seed=5).phases, cmlarm.Encoder(64, seed=6).phases)


def test_circular_states_ring_and_orthogonal():
    m = 11
    s = cmlarm.circular_states(1024, m, seed=4)
    step = cmlarm.circular_step(s)
    np.testing.assert_allclose(s * step, np.roll(s, -1, axis=0), atol=1e-4)  # s_m (.) step = s_1
    sims = cmlarm.similarity_all(s[0], s)
    assert sims[0] == pytest.approx(1.0) and np.max(np.abs(sims[1:])) < 0.12


def test_circular_literal_reading():
    m = 8
    s = cmlarm.circular_states(256, m, seed=4, literal=True, dtype=np.complex128)
    np.testing.assert_allclose(cmlarm.similarity_all(s[0], s), np.cos(2 * np.pi * np.arange(m) / m), atol=1e-9)
    np.testing.assert_allclose(cmlarm.circular_step(s), np.exp(2j * np.pi / m), atol=1e-12)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cmlarm.Encoder(d=0), "d"),
        (lambda: cmlarm.Encoder(axes=0), "axes"),
        (lambda: cmlarm.Encoder(bandwidth=0), "bandwidth"),
        (lambda: cmlarm.Encoder(bandwidth=float("inf")), "bandwidth"),
        (lambda: cmlarm.Encoder(16).encode([np.nan, 1.0]), "points"),
        (lambda: cmlarm.Encoder(16).encode([[0.0, 1.0], [np.inf, 1.0]]), "points"),
        (lambda: cmlarm.Encoder(16).encode([1.0, 2.0, 3.0]), "points"),
        (lambda: cmlarm.Encoder(16).encode(np.zeros((0, 2))), "points"),
        (lambda: cmlarm.Encoder(16).encode(np.zeros((2, 2, 2))), "points"),
        (lambda: cmlarm.Encoder(16).encode(["a", "b"]), "points"),
        (lambda: cmlarm.Encoder(16).encode([1 + 1j, 2]), "points"),
        (lambda: cmlarm.Encoder(16).encode([1.0, 2.0], dtype="int8"), "dtype"),
        (lambda: cmlarm.Encoder(16).kernel([0.1]), "delta"),
        (lambda: cmlarm.Encoder(16).kernel([1e308, 0.0]), "delta"),
        (lambda: cmlarm.Encoder(64).encode([1e308, 0.0]), "points"),
        (lambda: cmlarm.Encoder(64, bandwidth=0.5).encode([1e12, 0.0]), "points"),
        (lambda: cmlarm.Encoder(8, bandwidth=5e-324), "bandwidth"),
        (lambda: cmlarm.circular_states(16, 1), "m"),
        (lambda: cmlarm.circular_states(0, 4), "d"),
        (lambda: cmlarm.circular_step(np.ones((1, 4), np.complex64)), "states"),
    ],
)
def test_bad_input_names_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        call()
