import numpy as np
import pytest

import cmlarm


@pytest.fixture(scope="module")
def books():
    return cmlarm.Codebooks([cmlarm.random_phasors(1024, m, seed=20 + m) for m in (19, 23, 29)])


def numpy_resonator_step(books_np, p, x, ridge=0.0):
    """Reference sequential resonator iteration with the B B^+ projection, or with ridge > 0 the ridge
    projection B (B^H B + ridge mean(diag) I)^-1 B^H (the library default, ridge 0.03)."""
    out = [v.copy() for v in x]
    for k, B in enumerate(books_np):
        u = p.copy()
        for j in range(len(out)):
            if j != k:
                u = u * np.conj(out[j])
        if ridge > 0:
            G = B.conj().T @ B
            z = B @ np.linalg.solve(G + ridge * np.mean(np.real(np.diag(G))) * np.eye(len(G)), B.conj().T @ u)
        else:
            z = B @ (np.linalg.pinv(B, rcond=1e-6) @ u)
        out[k] = z / np.abs(z)
    return out


def test_codebooks_basics(books):
    assert books.sizes == [19, 23, 29] and books.count == 3 and len(books) == 3 and books.d == 1024
    assert books.configurations == 19 * 23 * 29
    np.testing.assert_allclose(books.product([1, 2, 3]), books.book(0)[1] * books.book(1)[2] * books.book(2)[3], rtol=1e-5)


@pytest.mark.parametrize("method", ["resonator", "hopfield"])
def test_exact_recovery_random_codebooks(books, method):
    rng = np.random.default_rng(0)
    truth = np.stack([rng.integers(0, m, 60) for m in (19, 23, 29)], axis=1)
    targets = np.stack([books.product(list(map(int, t))) for t in truth])
    res = cmlarm.factorize_batch(books, targets, cmlarm.FactorizeConfig(method=method))
    exact = np.mean([r.indices == list(map(int, t)) for r, t in zip(res, truth)])
    assert exact >= 0.98
    assert all(r.converged and r.similarity >= 0.99 for r in res)


@pytest.mark.parametrize("ridge", [0.0, 0.03])
def test_first_iteration_matches_numpy_reference(ridge):
    """One initialization, one iteration: the library's estimate equals the numpy reference."""
    enc = cmlarm.Encoder(d=512, seed=3)
    bks = [cmlarm.ring_cml(enc, m).states for m in (5, 7)]
    B = cmlarm.Codebooks(bks)
    p = enc.encode([0.4, 1.1])
    r = cmlarm.factorize(B, p, cmlarm.FactorizeConfig(max_iterations=1, max_inits=1, threshold=1.0,
                                                      threshold_floor=1.0, trace=True, ridge=ridge))
    books_np = [b.T.astype(np.complex128) for b in bks]  # the reference in double, on the same complex64 entries
    x0 = [s / np.abs(s) for s in (b.sum(axis=1) for b in books_np)]
    x1 = numpy_resonator_step(books_np, p.astype(np.complex128), x0, ridge)
    for k, B_k in enumerate(books_np):
        ref = np.real(B_k.conj().T @ x1[k]) / (np.linalg.norm(B_k, axis=0) * np.linalg.norm(x1[k]))
        np.testing.assert_allclose(r.trace[k][1], ref, atol=1e-5)  # complex64 arithmetic


def test_result_record_and_trace(books):
    p = books.product([3, 4, 5])
    r = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(trace=True, parallel=1))  # one initialization at a time
    d = r.to_dict()
    for key in ("indices", "similarity", "similarity_real", "similarity_magnitude", "threshold", "inits",
                "iterations", "converged", "reason", "factor_similarities", "first_init", "first_round", "rounds"):
        assert key in d
    assert d["indices"] == [3, 4, 5] and d["inits"] == 1 and d["first_init"] and d["rounds"] == 1
    assert [t.shape[1] for t in r.trace] == [19, 23, 29] and r.trace[0].shape[0] == r.iterations + 1
    assert cmlarm.FactorizeConfig().to_dict()["projection"] == "pinv"


def test_acceptance_real_vs_magnitude(books):
    p = books.product([1, 2, 3]) * np.complex64(np.exp(1j * 2.5))
    mag = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(acceptance="magnitude"))
    assert mag.indices == [1, 2, 3] and mag.first_round
    real = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(acceptance="real", max_inits=2, threshold_floor=0.9))
    assert not real.converged and real.inits == 20 and real.similarity < 0.9


def test_solutions_and_closest():
    enc = cmlarm.Encoder(seed=0)
    cmls = [cmlarm.ring_cml(enc, m) for m in (19, 23, 29)]
    B = cmlarm.Codebooks([c.states for c in cmls])
    sols = cmlarm.factorize_solutions(B, enc.encode([1.0, 1.5]), inits=20, config=cmlarm.FactorizeConfig(seed=3))
    configs = [s.indices for s in sols]
    assert len(configs) == len({tuple(c) for c in configs}) and len(configs) >= 1
    assert all(s.similarity >= 0.99 for s in sols)
    i = cmlarm.closest_configuration(configs, [0, 0, 0], [19, 23, 29], [True, True, True])
    cost = lambda c: sum(min(abs(a), m - abs(a)) for a, m in zip(c, (19, 23, 29)))
    assert cost(configs[i]) == min(cost(c) for c in configs)


def test_admissible_filter_from_python():
    enc = cmlarm.Encoder(seed=0)
    B = cmlarm.Codebooks([cmlarm.ring_cml(enc, m).states for m in (19, 23, 29)])
    p = enc.encode([1.0, 1.5])
    seen = []

    def only_first_segment_up(idx):
        seen.append(list(idx))
        return idx[0] < 10  # first segment in the upper half-plane
    r = cmlarm.factorize(B, p, cmlarm.FactorizeConfig(seed=2), admissible=only_first_segment_up)
    assert seen and r.indices and r.indices[0] < 10 and r.converged
    none = cmlarm.factorize(B, p, cmlarm.FactorizeConfig(max_inits=2, threshold_floor=0.98),
                            admissible=lambda idx: False)
    assert none.indices == [] and not none.converged and none.inits == 4


def test_exhaustive_is_optimal(books):
    r = cmlarm.exhaustive_search(books, books.product([7, 8, 9]))
    assert r.indices == [7, 8, 9] and r.similarity == pytest.approx(1.0, abs=1e-5) and r.above_threshold == 1
    assert r.configurations == 19 * 23 * 29


def test_batch_is_independent_of_threads(books):
    t = np.stack([books.product([i, i, i]) for i in range(5)])
    a = cmlarm.factorize_batch(books, t, threads=1)
    b = cmlarm.factorize_batch(books, t, threads=2)
    assert [r.indices for r in a] == [r.indices for r in b] == [[i, i, i] for i in range(5)]


P = cmlarm.random_phasors(64, seed=1)
B64 = cmlarm.Codebooks([cmlarm.random_phasors(64, 3, seed=2), cmlarm.random_phasors(64, 4, seed=3)])


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cmlarm.Codebooks([]), "codebooks"),
        (lambda: cmlarm.Codebooks([np.zeros((0, 64), np.complex64)]), r"codebooks\[0\]"),
        (lambda: cmlarm.Codebooks([cmlarm.random_phasors(64, 3), cmlarm.random_phasors(32, 3)]), r"codebooks\[1\]"),
        (lambda: cmlarm.Codebooks([np.full((3, 64), np.nan, np.complex64)]), r"codebooks\[0\]"),
        (lambda: cmlarm.Codebooks([np.ones((3, 64))]), r"codebooks\[0\]"),
        (lambda: cmlarm.factorize(B64, P[:10]), "p"),
        (lambda: cmlarm.factorize(B64, np.where(np.arange(64) == 0, 0, P).astype(np.complex64)), "p"),
        (lambda: cmlarm.factorize(B64, np.where(np.arange(64) == 0, np.nan, P).astype(np.complex64)), "p"),
        (lambda: cmlarm.FactorizeConfig(threshold=0), "threshold"),
        (lambda: cmlarm.FactorizeConfig(threshold=1.01), "threshold"),
        (lambda: cmlarm.FactorizeConfig(beta=0), "beta"),
        (lambda: cmlarm.FactorizeConfig(beta=-1), "beta"),
        (lambda: cmlarm.FactorizeConfig(max_iterations=0), "max_iterations"),
        (lambda: cmlarm.FactorizeConfig(max_inits=0), "max_inits"),
        (lambda: cmlarm.FactorizeConfig(threshold_floor=0), "threshold_floor"),
        (lambda: cmlarm.FactorizeConfig(method="annealing"), "method"),
        (lambda: cmlarm.FactorizeConfig(order="random"), "order"),
        (lambda: cmlarm.FactorizeConfig(acceptance="cosine"), "acceptance"),
        (lambda: cmlarm.FactorizeConfig(projection="svd"), "projection"),
        (lambda: cmlarm.factorize(B64, P, current=[0]), "current"),
        (lambda: cmlarm.factorize(B64, P, current=[0, 9]), "current"),
        (lambda: cmlarm.factorize_batch(B64, np.zeros((0, 64), np.complex64)), "targets"),
        (lambda: cmlarm.factorize_batch(B64, np.stack([P, np.where(np.arange(64) == 3, np.nan, P)]).astype(np.complex64)),
         r"targets\[1\]"),
        (lambda: cmlarm.factorize_solutions(B64, P, inits=0), "inits"),
        (lambda: cmlarm.exhaustive_search(B64, P, acceptance="x"), "acceptance"),
        (lambda: cmlarm.closest_configuration([[0, 9]], [0, 0], [3, 4], [True, True]), "candidates"),
        (lambda: cmlarm.closest_configuration([[0, 1]], [0, 0], [3], [True, True]), "sizes"),
        (lambda: cmlarm.closest_configuration([[0, 1]], [0, 0], [3, 4], [True]), "ring"),
        (lambda: cmlarm.closest_configuration([[0]], [0, 0], [3, 4], [True, True]), "candidates"),
        (lambda: B64.book(5), "k"),
        (lambda: B64.product([0]), "indices"),
        (lambda: cmlarm.factorize_batch(B64, np.stack([P, P]), current=[[0, 0]]), "current"),
        (lambda: cmlarm.FactorizeConfig(parallel=0), "parallel"),
        (lambda: cmlarm.factorize(B64, np.array(["a"] * 64)), "p"),
        (lambda: cmlarm.factorize_solutions(B64, np.array(["a"] * 64)), "p"),
        (lambda: cmlarm.exhaustive_search(B64, np.array(["a"] * 64)), "p"),
        (lambda: cmlarm.factorize_batch(B64, np.array([["a"] * 64] * 2)), "targets"),
        (lambda: cmlarm.FactorizeConfig(threshold_step=1e-300), "threshold_step"),
        (lambda: cmlarm.FactorizeConfig(parallel=5000), "parallel"),
        (lambda: cmlarm.FactorizeConfig(budget=0), "budget"),
        (lambda: cmlarm.FactorizeConfig(budget=-3), "budget"),
        (lambda: cmlarm.FactorizeConfig(deadline=0), "deadline"),
        (lambda: cmlarm.FactorizeConfig(deadline=float("nan")), "deadline"),
        (lambda: cmlarm.FactorizeConfig(exhaustive_limit=0), "exhaustive_limit"),
        (lambda: cmlarm.FactorizeConfig(polish_candidates=0), "polish_candidates"),
        (lambda: cmlarm.FactorizeConfig(polish_candidates=5000), "polish_candidates"),
        (lambda: cmlarm.FactorizeConfig(beta_start=0), "beta_start"),
        (lambda: cmlarm.FactorizeConfig(beta_start=float("inf")), "beta_start"),
        (lambda: cmlarm.FactorizeConfig(anneal_iterations=-1), "anneal_iterations"),
        (lambda: cmlarm.FactorizeConfig(ridge=-0.1), "ridge"),
        (lambda: cmlarm.FactorizeConfig(ridge=float("nan")), "ridge"),
        (lambda: cmlarm.factorize(B64, P, cmlarm.FactorizeConfig(method="exhaustive", exhaustive_limit=5)), "method"),
        (lambda: cmlarm.factorize_solutions(B64, P, 3, cmlarm.FactorizeConfig(method="exhaustive")), "method"),
    ],
)
def test_bad_input_names_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        call()


def test_a_round_advances_its_initializations_like_single_runs(books):
    """A block of 8 initializations gives the configurations that 8 one-at-a-time runs give (same draws)."""
    p = books.product([7, 11, 13]) * 0.8 + books.product([1, 2, 3]) * 0.6  # two good configurations
    p = (p / np.abs(p)).astype(np.complex64)
    one = dict(max_iterations=30, readout_every_iteration=False, threshold=0.3, threshold_floor=0.3, seed=5)
    single = cmlarm.factorize_solutions(books, p, 16, cmlarm.FactorizeConfig(parallel=1, **one))
    block = cmlarm.factorize_solutions(books, p, 16, cmlarm.FactorizeConfig(parallel=8, **one))
    assert {tuple(r.indices) for r in single} == {tuple(r.indices) for r in block}
    assert [r.inits for r in single] == [r.inits for r in block]


def test_rounds_budget_and_deadline(books):
    noise = cmlarm.random_phasors(1024, seed=99)  # no configuration matches
    r = cmlarm.factorize(books, noise, cmlarm.FactorizeConfig(budget=12, parallel=8))
    assert not r.converged and r.inits == 12 and r.rounds == 2 and "budget" in r.reason and len(r.indices) == 3
    t = cmlarm.factorize(books, noise, cmlarm.FactorizeConfig(deadline=1e-4, parallel=4))
    assert not t.converged and "deadline" in t.reason and t.inits < 50
    ok = cmlarm.factorize(books, books.product([4, 5, 6]), cmlarm.FactorizeConfig(parallel=8))
    assert ok.converged and ok.first_round and ok.rounds == 1 and ok.inits == 8 and ok.indices == [4, 5, 6]


def test_exhaustive_method_is_the_exhaustive_search():
    arm = cmlarm.Arm(cmlarm.preset("paper", d=512, seed=3))
    p = arm.encoder.encode([1.1, -0.7])
    r = cmlarm.factorize(arm.codebooks, p, cmlarm.FactorizeConfig(method="exhaustive"))
    e = cmlarm.exhaustive_search(arm.codebooks, p, acceptance="magnitude")
    assert r.indices == e.indices and r.similarity == pytest.approx(e.similarity, abs=1e-5) and r.inits == 0
    # the admissible filter picks the best admissible configuration
    f = cmlarm.factorize(arm.codebooks, p, cmlarm.FactorizeConfig(method="exhaustive"),
                         admissible=lambda idx: idx[0] != e.indices[0])
    assert f.indices[0] != e.indices[0] and f.similarity <= r.similarity
    # the GEMM scan agrees with a direct numpy computation on a few configurations
    B = [arm.codebooks.book(k).astype(np.complex128) for k in range(3)]
    q = B[0][e.indices[0]] * B[1][e.indices[1]] * B[2][e.indices[2]]
    assert abs(np.vdot(p.astype(np.complex128), q)) / 512 == pytest.approx(e.similarity, abs=1e-5)


def test_pair_ascent_raises_the_similarity_and_respects_admissible():
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=512, seed=2))
    rng = np.random.default_rng(3)
    raised = 0
    for t in rng.uniform([0.3, 0.3], [2.0, 1.5], size=(8, 2)):
        p = arm.encoder.encode(t)
        plain = cmlarm.factorize(arm.codebooks, p, cmlarm.FactorizeConfig(polish=False, seed=4), admissible=arm.valid)
        tuned = cmlarm.factorize(arm.codebooks, p, cmlarm.FactorizeConfig(polish=True, seed=4), admissible=arm.valid)
        assert tuned.similarity >= plain.similarity - 1e-6 and arm.valid(tuned.indices)
        assert tuned.polished == (tuned.indices != plain.indices)
        raised += tuned.polished
        # the reported similarity is that of the returned configuration
        q = np.prod([arm.codebooks.book(k)[i].astype(np.complex128) for k, i in enumerate(tuned.indices)], axis=0)
        assert abs(np.vdot(p.astype(np.complex128), q)) / 512 == pytest.approx(tuned.similarity, abs=1e-4)
    assert raised > 0


def test_an_error_in_a_worker_thread_reaches_the_caller(sigint):
    """An exception inside factorize_batch's pool (here Ctrl-C) is raised in the caller once every thread
    has stopped, not an abort."""
    import _thread
    import threading
    import time

    books = cmlarm.Codebooks([cmlarm.random_phasors(2048, 50, seed=k) for k in range(4)])
    hard = cmlarm.random_phasors(2048, 64, seed=5)  # no exact products: every target runs all its initializations
    cfg = cmlarm.FactorizeConfig(threshold_floor=0.98)
    t0 = time.perf_counter()
    cmlarm.factorize_batch(books, hard[:2], cfg, threads=2)  # one target per thread, uninterrupted: the unit
    one_each = time.perf_counter() - t0
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        cmlarm.factorize_batch(books, hard, cfg, threads=2)
    timer.cancel()
    # stopped within a few targets' time per thread, not after the 32 each the whole batch would take (a ratio
    # measured in this run: a fixed bound of 30 s failed at 31.8 s under ASan on a slow day)
    assert time.perf_counter() - t0 < 0.3 + 8 * one_each


@pytest.mark.parametrize("scale", [1e-30, 1e30])
def test_the_scale_of_a_target_does_not_matter(books, scale):
    p = books.product([1, 2, 3])
    r = cmlarm.factorize(books, (p * scale).astype(np.complex64))
    assert r.indices == [1, 2, 3] and r.converged and r.similarity == pytest.approx(1.0, abs=1e-4)
    e = cmlarm.exhaustive_search(books, (p * scale).astype(np.complex64))
    assert e.indices == [1, 2, 3] and e.similarity == pytest.approx(1.0, abs=1e-4)


def test_codebook_scales_are_bounded():
    b = cmlarm.random_phasors(16, 3, seed=1)
    for scale in (np.float32(1e20), np.float32(1e-20)):
        with pytest.raises(ValueError, match=r"^codebooks\[0\]: entry 0 has RMS modulus"):
            cmlarm.Codebooks([b * scale, b])
    ok = cmlarm.Codebooks([b * np.float32(3.0), cmlarm.random_phasors(16, 3, seed=2)])  # moderate scales are fine
    assert cmlarm.factorize(ok, ok.product([2, 1])).indices == [2, 1]


def test_more_polish_candidates_never_lower_the_similarity():
    """The best decoding is polished first; a further candidate replaces it only with a higher similarity."""
    arm = cmlarm.Arm(cmlarm.preset("paper", d=512, seed=5))
    rng = np.random.default_rng(6)
    raised = 0
    for t in rng.uniform(-2.0, 2.0, size=(12, 2)):
        p = arm.encoder.encode(t)
        one = cmlarm.factorize(arm.codebooks, p, cmlarm.FactorizeConfig(polish_candidates=1, seed=2))
        four = cmlarm.factorize(arm.codebooks, p, cmlarm.FactorizeConfig(polish_candidates=4, seed=2))
        assert four.similarity >= one.similarity - 1e-6
        assert (four.inits, four.rounds) == (one.inits, one.rounds)  # the same search, only the ascent differs
        q = np.prod([arm.codebooks.book(k)[i].astype(np.complex128) for k, i in enumerate(four.indices)], axis=0)
        assert abs(np.vdot(p.astype(np.complex128), q)) / 512 == pytest.approx(four.similarity, abs=1e-4)
        raised += four.similarity > one.similarity + 1e-6
    assert raised > 0


def test_decoding_from_the_unbound_estimate_recovers_exact_products(books):
    """decode_unbound (|b^H u| from the cleanup's coefficients) and the estimates' own cosines both recover
    exact products."""
    rng = np.random.default_rng(8)
    for _ in range(10):
        idx = [int(rng.integers(m)) for m in books.sizes]
        for unbound in (True, False):
            r = cmlarm.factorize(books, books.product(idx), cmlarm.FactorizeConfig(decode_unbound=unbound, seed=3))
            assert r.converged and r.indices == idx, unbound
    # the factor similarities are the final estimates' own with their entries in either mode (the trace's last
    # row holds the estimates' real cosines; |Re| <= |.|); run to convergence (no read-out) they reach ~1
    for unbound in (True, False):
        for readout in (True, False):
            r = cmlarm.factorize(books, books.product(idx), cmlarm.FactorizeConfig(
                decode_unbound=unbound, readout_every_iteration=readout, seed=3, parallel=1, trace=True))
            for k, i in enumerate(idx):
                assert r.factor_similarities[k] >= abs(r.trace[k][-1][i]) - 1e-5
                assert readout or r.factor_similarities[k] > 0.99


def test_an_annealed_beta_that_starts_at_beta_is_no_annealing(books):
    p = books.product([3, 4, 5]) * 0.7 + books.product([8, 9, 10]) * 0.3
    p = (p / np.abs(p)).astype(np.complex64)
    base = dict(method="hopfield", seed=4, threshold=0.6, threshold_floor=0.5)
    flat = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(anneal_iterations=0, **base))
    same = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(beta_start=160.0, anneal_iterations=25, **base))
    ramp = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(beta_start=5.0, anneal_iterations=25, **base))
    assert (flat.indices, flat.iterations) == (same.indices, same.iterations)
    assert ramp.iterations != flat.iterations  # a low start changes the dynamics


def test_the_ridge_projection_tends_to_the_pseudo_inverse(books):
    """ridge -> 0 gives the pseudo-inverse's iterations (codebooks of full column rank); any ridge still
    recovers exact products."""
    p = books.product([2, 3, 4]) * 0.6 + books.product([5, 6, 7]) * 0.4
    p = (p / np.abs(p)).astype(np.complex64)
    one = dict(seed=3, threshold=0.5, threshold_floor=0.5, polish=False, parallel=1, max_inits=1)
    pinv = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(ridge=0.0, trace=True, **one))
    tiny = cmlarm.factorize(books, p, cmlarm.FactorizeConfig(ridge=1e-7, trace=True, **one))
    assert tiny.indices == pinv.indices and tiny.iterations == pinv.iterations
    for a, b in zip(tiny.trace, pinv.trace):
        assert np.allclose(a, b, atol=1e-3)
    for ridge in (0.03, 1.0):
        r = cmlarm.factorize(books, books.product([9, 10, 11]), cmlarm.FactorizeConfig(ridge=ridge, seed=1))
        assert r.converged and r.indices == [9, 10, 11]
