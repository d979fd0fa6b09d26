import numpy as np
import pytest

import cmlarm


@pytest.fixture(scope="module")
def enc():
    return cmlarm.Encoder(d=1024, seed=0)


def ring_distance(a, b, m):
    return min((a - b) % m, (b - a) % m)


def test_ring_cml_structure(enc):
    c = cmlarm.ring_cml(enc, 7, radius=0.5)
    assert c.states.shape == (7, 1024) and c.actions.shape == (14, 1024) and c.edges.shape == (14, 2)
    e = c.edges
    np.testing.assert_allclose(c.actions, c.states[e[:, 1]] - c.states[e[:, 0]], atol=1e-6)
    g = c.gating
    assert g.shape == (14, 7)
    assert np.array_equal(g, (e[:, [0]] == np.arange(7)[None, :]).astype(float))
    a = c.node_angles
    pts = 0.5 * np.c_[np.cos(a), np.sin(a)]
    np.testing.assert_allclose(c.states, enc.encode(pts), atol=1e-5)
    # pinv is a pseudo-inverse of A (as columns): A A^+ A = A
    A = c.actions.T.astype(np.complex128)
    P = c.pinv.astype(np.complex128)
    np.testing.assert_allclose(A @ P @ A, A, atol=2e-3)


def test_step_matches_numpy_reference(enc):
    """The C++ step equals Eq. 3-4 written in numpy: u = Re(pinv(A) (s_d - s_t)), gate, argmax."""
    c = cmlarm.ring_cml(enc, 23)
    S, A, G = c.states.T.astype(np.complex128), c.actions.T.astype(np.complex128), c.gating
    P = np.linalg.pinv(A, rcond=1e-6)
    for cur, goal in [(0, 5), (3, 20), (10, 11), (22, 9)]:
        u = np.real(P @ (S[:, goal] - S[:, cur]))
        gated = np.where(G[:, cur] > 0, u, -np.inf)
        assert c.choose_edge(cur, goal) == int(np.argmax(gated))
        np.testing.assert_allclose(c.utility(cur, goal), u, atol=1e-3)


def test_plan_keeps_states_and_nodes(enc):
    c = cmlarm.ring_cml(enc, 19)
    p = c.plan(2, 6, cmlarm.PlanConfig(keep_states=True))
    assert p.arrived and p.status == "arrived" and p.nodes == [2, 3, 4, 5, 6] and p.steps == 4
    assert p.states.shape == (5, 1024)
    np.testing.assert_allclose(p.states, c.states[p.nodes], atol=1e-5)
    assert c.plan(4, 4).steps == 0 and c.plan(4, 4).arrived
    assert c.plan(2, 6).states is None


def test_max_steps_bounds_plan(enc):
    p = cmlarm.ring_cml(enc, 19).plan(0, 9, cmlarm.PlanConfig(max_steps=2))
    assert p.status == "max_steps" and p.steps == 2 and not p.arrived and "max_steps" in p.reason


def test_noisy_inputs_cleaned_up(enc):
    c = cmlarm.ring_cml(enc, 19)
    noise = cmlarm.random_phasors(1024, 2, seed=5)
    p = c.plan(c.states[2] + noise[0], c.states[9] + noise[1])
    assert p.arrived and p.nodes[0] == 2 and p.nodes[-1] == 9
    with pytest.raises(ValueError, match="^start: matches no node"):
        c.plan(noise[0], c.states[9])
    with pytest.raises(ValueError, match="^goal: matches no node"):
        c.plan(c.states[2], noise[1])


def test_blocked_nodes_and_edges_never_entered():
    """Random blocks on rings: plans never enter a blocked node or take a blocked edge, always end,
    and arrive exactly when the goal is reachable."""
    rng = np.random.default_rng(1)
    enc = cmlarm.Encoder(d=1024, seed=2)
    for trial in range(12):
        m = int(rng.integers(8, 24))
        c = cmlarm.ring_cml(enc, m)
        blocked = set(int(b) for b in rng.choice(m, size=int(rng.integers(1, 3)), replace=False))
        bad_edges = set(int(e) for e in rng.choice(2 * m, size=int(rng.integers(0, 3)), replace=False))
        for b in blocked:
            c.block_node(b)
        for e in bad_edges:
            c.block_edge(e)
        for s in range(m):
            if s in blocked:
                continue
            hops = c.hops_from(s)
            for g in range(m):
                p = c.plan(s, g)
                assert not (set(p.nodes[1:]) & blocked)
                assert not (set(p.edges) & bad_edges)
                assert p.arrived == (hops[g] >= 0), (trial, s, g, p.status, p.reason)
                if not p.arrived:
                    assert p.status == "unreachable"


def test_circular_cml(enc):
    c = cmlarm.circular_cml(1024, 16, seed=3)
    assert c.nearest_node(np.pi) == 8
    p = c.plan(1, 14)
    assert p.arrived and p.steps == 3
    step = cmlarm.circular_step(c.states)
    np.testing.assert_allclose(c.states * step, np.roll(c.states, -1, axis=0), atol=1e-4)


def test_learned_cml_is_reproducible():
    e = cmlarm.ring_edges(9)
    a = cmlarm.learn_cml(9, e, d=64, epochs=2, seed=4)
    b = cmlarm.learn_cml(9, e, d=64, epochs=2, seed=4)
    assert np.array_equal(a.states, b.states) and np.array_equal(a.actions, b.actions)
    assert np.allclose(a.states.imag, 0)


def test_explicit_cml_from_arrays():
    s = cmlarm.random_phasors(256, 4, seed=1)
    c = cmlarm.Cml(s, [[0, 1], [1, 2], [2, 3], [1, 0], [2, 1], [3, 2]])
    assert c.plan(0, 3).steps == 3
    with pytest.raises(ValueError, match="^states: .*complex64"):  # Python's CMLs are complex64 only
        cmlarm.Cml(s.astype(np.complex128), np.array([[0, 1], [1, 0]]))
    assert not hasattr(cmlarm, "Cml128") and not hasattr(cmlarm, "Codebooks128")
    assert cmlarm.random_connected_graph(10, 2, 4, seed=1).shape[1] == 2
    assert cmlarm.bfs_hops(3, [[0, 1], [1, 2]], 0) == [0, 1, 2]


S4 = cmlarm.random_phasors(64, 4, seed=0)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cmlarm.Cml(S4, np.zeros((0, 2), int)), "edges"),
        (lambda: cmlarm.Cml(S4, [[0, 4]]), "edges"),
        (lambda: cmlarm.Cml(S4, [[0, 1, 2]]), "edges"),
        (lambda: cmlarm.Cml(S4, [[0.5, 1]]), "edges"),
        (lambda: cmlarm.Cml(S4.astype(np.complex128), [[0, 1]]), "states"),
        (lambda: cmlarm.Cml(np.zeros((0, 64), np.complex64), [[0, 1]]), "states"),
        (lambda: cmlarm.Cml(np.where(np.arange(64) == 3, np.nan, S4), [[0, 1]]), "states"),
        (lambda: cmlarm.Cml(S4, [[0, 1]], actions=np.ones((1, 32), np.complex64)), "actions"),
        (lambda: cmlarm.Cml(S4, [[0, 1]], actions=np.ones((2, 64), np.complex64)), "edges"),
        (lambda: cmlarm.Cml(S4, [[0, 1]], node_angles=[0.0, 1.0]), "node_angles"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 1), "m"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5, radius=0), "radius"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5, radius=-2), "radius"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5, offset=np.nan), "offset"),
        (lambda: cmlarm.linear_cml(cmlarm.Encoder(64), 5, 1.0, 1.0, 1.0), "stop"),
        (lambda: cmlarm.linear_cml(cmlarm.Encoder(64), 5, 1.0, 2.0, 1.0), "stop"),
        (lambda: cmlarm.linear_cml(cmlarm.Encoder(64), 5, 1.0, np.nan, 1.0), "start"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64, axes=3), 5), "encoder"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).plan(0, 5), "goal"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).plan(-1, 2), "start"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).plan(0, 2, cmlarm.PlanConfig(max_steps=-1)), "max_steps"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).plan(0, S4[0]), "goal"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).block_node(7), "node"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(8), 5).plan("abc", "def"), "start"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(8), 5).locate(np.array(["a"] * 8)), "state"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).block_edge(10), "edge"),
        (lambda: cmlarm.ring_cml(cmlarm.Encoder(64), 5).nearest_node(np.nan), "angle"),
        (lambda: cmlarm.Cml(S4, [[0, 1]]).nearest_node(0.0), "node_angles"),
        (lambda: cmlarm.learn_cml(5, cmlarm.ring_edges(5), eta_q=0), "eta_q"),
        (lambda: cmlarm.learn_cml(5, cmlarm.ring_edges(5), d=0), "d"),
        (lambda: cmlarm.learn_cml(5, [[0, 7]]), "edges"),
        (lambda: cmlarm.random_connected_graph(1), "n"),
        (lambda: cmlarm.bfs_hops(3, [[0, 7]], 0), "edges"),
        (lambda: cmlarm.bfs_hops(3, [[0, 1]], 5), "start"),
        (lambda: cmlarm.bfs_hops(0, [[0, 1]], 0), "n"),
        (lambda: cmlarm.circular_cml(64, 1), "m"),
    ],
)
def test_bad_input_names_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        call()


def test_indistinguishable_states_are_refused():
    enc = cmlarm.Encoder(d=256, seed=0)
    # a linear range of 2 pi: its first and last states coincide
    with pytest.raises(ValueError, match="^states: nodes 0 and 14 are indistinguishable"):
        cmlarm.linear_cml(enc, 15, 1.0, 0.0, 2 * np.pi)
    with pytest.raises(ValueError, match="^states: .*indistinguishable"):
        cmlarm.ring_cml(enc, 5, radius=1e-300)
    with pytest.raises(ValueError, match="^states: .*indistinguishable"):
        cmlarm.ring_cml(cmlarm.Encoder(d=256, bandwidth=1e300), 5)
    with pytest.raises(ValueError, match="^m: is 20000; must be in 1..4096"):
        cmlarm.ring_cml(cmlarm.Encoder(d=16), 20000)
    with pytest.raises(ValueError, match="^states: has 5000 nodes; a CML has at most 4096"):
        cmlarm.Cml(cmlarm.random_phasors(16, 5000), [[0, 1]])
    assert cmlarm.linear_cml(enc, 15, 1.0, 0.0, 1.9 * np.pi).num_nodes == 15  # a range short of the circle is fine


def test_given_actions_never_lead_into_a_blocked_node():
    enc = cmlarm.Encoder(d=512, seed=3)
    ring = cmlarm.ring_cml(enc, 11)
    edges = ring.edges
    rng = np.random.default_rng(0)
    actions = ring.actions[rng.permutation(len(edges))]  # actions that do not match their edges
    c = cmlarm.Cml(ring.states, edges, actions)
    c.block_node(3)
    for s in range(11):
        for g in range(11):
            if s == g or s == 3:
                continue
            p = c.plan(s, g)
            assert 3 not in p.nodes[1:]
            for e, a, b in zip(p.edges, p.nodes, p.nodes[1:]):  # every step is its edge
                assert (edges[e][0], edges[e][1]) == (a, b)
            if not p.arrived:
                assert p.status in ("lost", "unreachable", "no_action", "loop", "max_steps")


def test_blocking_nodes_at_once_equals_one_by_one():
    enc = cmlarm.Encoder(d=256, seed=2)
    one, many = (cmlarm.linear_cml(enc, 40, 1.0, -1.0, 1.0) for _ in range(2))
    for n in (5, 6, 30):
        one.block_node(n)
    many.block_nodes([5, 6, 30])
    assert [many.node_blocked(n) for n in range(40)] == [one.node_blocked(n) for n in range(40)]
    np.testing.assert_array_equal(many.gating, one.gating)
    for s, g in ((10, 25), (7, 29), (31, 39)):
        assert many.plan(s, g).nodes == one.plan(s, g).nodes
        assert many.plan(s, g).arrived
    assert many.plan(0, 10).status == "unreachable"  # 5 and 6 cut the line
    with pytest.raises(ValueError, match="node"):
        many.block_nodes([1, 40])
    assert not many.node_blocked(1)  # a refused list blocks none of it


def test_set_blocked_blocks_and_unblocks_nodes_and_edges_at_once():
    enc = cmlarm.Encoder(d=256, seed=2)
    one, many = (cmlarm.ring_cml(enc, 19) for _ in range(2))
    one.block_node(3)
    one.block_edge(10)
    many.set_blocked([3], [10])
    np.testing.assert_array_equal(many.gating, one.gating)
    assert many.plan(0, 6).nodes == one.plan(0, 6).nodes and many.plan(0, 6).steps == 13
    many.block_node(12)
    many.set_blocked([3], [10], blocked=False)  # only those: 12 stays blocked
    assert not many.node_blocked(3) and not many.edge_blocked(10) and many.node_blocked(12)
    assert many.plan(0, 6).steps == 6
    for nodes, edges, word in (([1, 19], [2], "node"), ([1], [2, 38], "edge")):
        with pytest.raises(ValueError, match=word):
            many.set_blocked(nodes, edges)
        assert not many.node_blocked(1) and not many.edge_blocked(2)  # a refused list changes none of it


def test_extreme_scales_name_their_argument():
    with pytest.raises(ValueError, match="^radius: is 1e[+]308, more than 1e12 bandwidths"):
        cmlarm.ring_cml(cmlarm.Encoder(8), 5, radius=1e308)
    with pytest.raises(ValueError, match="^states: "):
        cmlarm.Cml(cmlarm.random_phasors(8, 4) * np.float32(3e38), [[0, 1], [1, 2]])
    tiny = cmlarm.ring_cml(cmlarm.Encoder(1), 19)  # d = 1 (UBSan found a null reference here once)
    assert tiny.num_nodes == 19 and tiny.plan(0, 5).nodes[0] == 0
