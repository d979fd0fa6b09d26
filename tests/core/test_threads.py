"""Shared objects from 8 threads: a Cml whose blocks change while others plan, one Controller reached from
many threads, separate controllers in parallel, factorize_batch independent of the thread count."""

import threading

import numpy as np
import pytest

import cmlarm

THREADS = 8


def run_threads(target, n=THREADS):
    errors = []

    def wrapped(k):
        try:
            target(k)
        except Exception as err:  # collected, re-raised in the main thread
            errors.append(err)

    threads = [threading.Thread(target=wrapped, args=(k,)) for k in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]


def test_plans_while_blocks_change():
    m = 29
    cml = cmlarm.ring_cml(cmlarm.Encoder(d=512, seed=1), m)
    edges = cml.edges
    neighbours = {(int(a), int(b)) for a, b in edges}
    stop = threading.Event()
    plans = []

    def blocker():
        rng = np.random.default_rng(0)
        while not stop.is_set():
            cml.block_node(int(rng.integers(1, m)))
            cml.unblock_all()

    def planner(k):
        rng = np.random.default_rng(100 + k)
        for _ in range(150):
            s, g = (int(v) for v in rng.choice(m, 2, replace=False))
            p = cml.plan(s, g)
            plans.append((s, g, p.status, list(p.nodes)))

    b = threading.Thread(target=blocker)
    b.start()
    try:
        run_threads(planner)
    finally:
        stop.set()
        b.join()
    assert len(plans) == THREADS * 150
    for s, g, status, nodes in plans:
        assert nodes[0] == s and all(0 <= v < m for v in nodes)
        assert all((a, b) in neighbours for a, b in zip(nodes, nodes[1:]))  # every step follows an edge
        if status == "arrived":
            assert nodes[-1] == g
    cml.unblock_all()
    assert cml.plan(0, 14).arrived  # the final state is consistent


def test_one_controller_from_many_threads():
    ctl = cmlarm.make_controller("paper", d=512)
    start = list(ctl.current)
    rng = np.random.default_rng(3)
    targets = rng.uniform(-2.0, 2.0, size=(THREADS, 6, 2))
    results = []

    def reacher(k):
        for t in targets[k]:
            r = ctl.reach(t)
            results.append((list(r.start), list(r.indices), [list(x) for x in r.trajectory]))

    run_threads(reacher)
    assert len(results) == THREADS * 6
    for s, end, traj in results:
        assert traj[0] == s and traj[-1] == end
    # reaches ran one at a time: each starts where exactly one other ended (or at the first start)
    starts = [tuple(s) for s, _, _ in results]
    ends = [tuple(e) for _, e, _ in results]
    assert starts.count(tuple(start)) >= 1
    chain = [tuple(start)] + ends
    for s in starts:
        assert s in chain
    assert tuple(ctl.current) in ends


def test_separate_controllers_match_sequential_runs():
    targets = [(1.5, 1.2), (-1.0, 0.5), (0.2, 2.4)]

    def reach_all(method):
        ctl = cmlarm.make_controller("paper", method=method, d=512, seed=4)
        return [list(ctl.reach(t).indices) for t in targets]

    expected = {m: reach_all(m) for m in ("resonator", "hopfield")}
    got = {}

    def worker(k):
        method = ("resonator", "hopfield")[k % 2]
        got[k] = reach_all(method)

    run_threads(worker)
    for k, v in got.items():
        assert v == expected[("resonator", "hopfield")[k % 2]]


@pytest.mark.parametrize("method", ["resonator", "hopfield"])
def test_factorize_batch_independent_of_threads(method):
    arm = cmlarm.Arm(cmlarm.preset("paper", d=512, seed=2))
    rng = np.random.default_rng(5)
    P = arm.encoder.encode(rng.uniform(-2, 2, size=(24, 2)))
    cfg = cmlarm.FactorizeConfig(method=method, seed=7)
    runs = [cmlarm.factorize_batch(arm.codebooks, P, cfg, threads=t) for t in (1, 2, 8)]
    for other in runs[1:]:
        assert [r.indices for r in other] == [r.indices for r in runs[0]]
        assert [r.inits for r in other] == [r.inits for r in runs[0]]
