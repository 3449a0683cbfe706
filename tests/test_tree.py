"""The kd-tree neighbour search against brute force: h over 1000x, coincident particles, a particle
far away, a dense clump; and what each particle's candidates cost against its own neighbours."""
import numpy as np
import pytest

from sphsim.engine.neighbours.tree import build_tree, candidate_ranges, node_limits

SUPPORT = 2.0


def padded(points):
    x = np.zeros((3, points.shape[1]))
    x[: points.shape[0]] = points
    return x


def candidates(x, h, dim, symmetric=True):
    """(tree, positions and h in tree order, candidate index array of each particle)."""
    tree = build_tree(x, dim)
    lim = node_limits(tree, h[tree.order])
    R = candidate_ranges(tree, lim, SUPPORT, symmetric=symmetric, dim=dim)
    lists = []
    for i in range(x.shape[1]):
        g = R.group_of[i]
        rows = R.ranges[R.first[g]:R.first[g + 1]]
        cand = np.concatenate([np.arange(a, b) for a, b in rows])
        assert np.all(np.diff(cand) > 0)   # ranges ascend and never overlap
        lists.append(cand)
    return tree, x[:, tree.order], h[tree.order], lists


def assert_complete(x, h, dim):
    """Every pair within support * max(h_i, h_j) is among i's candidates (the force loops' need),
    and every j within support * h_i among the density-only lists."""
    for symmetric in (True, False):
        tree, xs, hs, lists = candidates(x, h, dim, symmetric)
        assert np.array_equal(np.sort(tree.order), np.arange(x.shape[1]))
        r = np.sqrt(((xs[:dim, :, None] - xs[:dim, None, :]) ** 2).sum(axis=0))
        reach = np.maximum(hs[:, None], hs[None, :]) if symmetric else hs[:, None]
        need = r < SUPPORT * reach
        for i, cand in enumerate(lists):
            missing = np.setdiff1d(np.flatnonzero(need[i]), cand)
            assert missing.size == 0, f"particle {i}: missing candidates {missing}"
    return tree, lists


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_h_spanning_1000x_against_brute_force(dim):
    rng = np.random.default_rng(dim)
    n = 600
    x = padded(rng.random((dim, n)))
    h = 1e-3 * np.exp(rng.uniform(0.0, np.log(1000.0), n))   # 1e-3 .. 1
    assert_complete(x, h, dim)


def test_coincident_particles_and_a_particle_far_away():
    rng = np.random.default_rng(4)
    star = rng.random((2, 300))
    same = np.full((2, 40), 0.5)             # 40 particles at one point: an unsplittable leaf
    far = np.array([[1e6], [-3e5]])
    x = padded(np.concatenate([star, same, far], axis=1))
    h = np.full(x.shape[1], 0.03)
    tree, lists = assert_complete(x, h, 2)
    assert tree.depth < 40   # the far particle costs a level or so, not a grid over the box
    lone = np.flatnonzero(tree.order == x.shape[1] - 1)[0]
    assert lists[lone].size == 1   # itself only


def test_dense_clump_costs_its_own_neighbour_count():
    """1e4 particles inside 1e-3 R beside a 300-particle star, each with an h for ~20 neighbours:
    a particle's candidates follow its own neighbour count, not the star's h."""
    rng = np.random.default_rng(5)
    star = rng.random((2, 300)) * 2 - 1
    clump = 1e-3 * rng.random((2, 10_000)) + 1.5
    x = padded(np.concatenate([star, clump], axis=1))
    ngb = 20
    h = np.concatenate([np.full(300, np.sqrt(ngb * 4 / (300 * np.pi)) / SUPPORT),
                        np.full(10_000, np.sqrt(ngb * 1e-6 / (1e4 * np.pi)) / SUPPORT)])
    tree, xs, hs, lists = candidates(x, h, 2)
    sizes = np.array([c.size for c in lists])
    in_clump = hs < 1e-3
    # With one cell size for all (the star's h) every clump particle would scan all 1e4.
    assert sizes[in_clump].mean() < 10 * ngb
    assert sizes.max() < 2000
    sample = np.flatnonzero(in_clump)[::97]
    r = np.sqrt(((xs[:2, sample, None] - xs[:2, None, :]) ** 2).sum(axis=0))
    need = r < SUPPORT * np.maximum(hs[sample, None], hs[None, :])
    for row, i in zip(need, sample):
        assert np.setdiff1d(np.flatnonzero(row), lists[i]).size == 0


def test_non_finite_positions_are_refused():
    from sphsim.engine.neighbours.cell_list import CellListError

    with pytest.raises(CellListError, match="non-finite"):
        build_tree(padded(np.array([[0.0, np.nan, 1.0]])), 1)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_neighbour_lists_hold_exactly_the_pairs_within_either_reach(dim):
    """Cut from the leaf candidates: j is in i's list iff r_ij < max(reach_i, reach_j) + slack_i
    + slack_j, in increasing j, whatever the number of threads (h over 100x, slack up to 0.3 h,
    a coincident pair)."""
    import numba

    from sphsim.engine.neighbours.lists import neighbour_lists

    rng = np.random.default_rng(20 + dim)
    n = 500
    x = padded(rng.random((dim, n)))
    x[:, 1] = x[:, 0]
    h = 0.3 * n ** (-1 / dim) * np.exp(rng.uniform(0.0, np.log(100.0), n))   # 0.3 - 30 spacings
    tree = build_tree(x, dim)
    xs, hs = x[:, tree.order], h[tree.order]
    slack = 0.3 * hs * rng.random(n)
    R = candidate_ranges(tree, node_limits(tree, hs), SUPPORT, dim=dim, slack=node_limits(tree, slack))
    before = numba.get_num_threads()
    try:
        per_threads = []
        for threads in (1, 2):
            numba.set_num_threads(threads)
            per_threads.append(neighbour_lists(R, xs, SUPPORT * hs, slack, dim))
    finally:
        numba.set_num_threads(before)
    one, two = per_threads
    assert np.array_equal(one.first, two.first) and np.array_equal(one.neighbours, two.neighbours)
    r = np.sqrt(((xs[:dim, :, None] - xs[:dim, None, :]) ** 2).sum(axis=0))
    want = r < SUPPORT * np.maximum(hs[:, None], hs[None, :]) + slack[:, None] + slack[None, :]
    assert want.sum() > (r < SUPPORT * np.maximum(hs[:, None], hs[None, :])).sum()   # the slack counts
    for i in range(n):
        assert np.array_equal(one.neighbours[one.first[i]:one.first[i + 1]], np.flatnonzero(want[i])), i


def test_order_within_leaves_follows_the_keys_not_the_input_order():
    """With the particle IDs as keys the tree order is a function of the particles alone: the
    same particles given in another order come out in the same order (what lets a resumed run
    rebuild its lists; tests/test_variable_h.py resumes bitwise)."""
    rng = np.random.default_rng(8)
    n = 700
    x = padded(rng.random((2, n)))
    x[:, 10:60] = x[:, [3]]   # an unsplittable leaf of 51 coincident particles
    ids = rng.permutation(n) + 1000
    shuffle = rng.permutation(n)
    a = build_tree(x, 2, ids)
    b = build_tree(x[:, shuffle], 2, ids[shuffle])
    assert np.array_equal(ids[a.order], ids[shuffle][b.order])
    plain = build_tree(x[:, shuffle], 2)   # keys: the input order
    assert not np.array_equal(ids[a.order], ids[shuffle][plain.order])


def test_neighbour_lists_agree_with_themselves_at_the_cut():
    """Particles an ulp either side of their pair's cut: counting and filling make the same
    comparison (compiled without fastmath, IEEE as NumPy does it), so every slot is written and
    the lists are exactly NumPy's rule (with FMA contraction in the vectorised count only, 172
    lists held unwritten slots and a near neighbour went missing)."""
    import numba

    from sphsim.engine.neighbours import Ranges
    from sphsim.engine.neighbours.lists import neighbour_lists

    rng = np.random.default_rng(11)
    n, s = 3001, 0.17
    reach, slack = np.full(n, 1.0), np.full(n, s)
    cut = 1.0 + 2 * s
    angle = rng.uniform(0, 2 * np.pi, n - 1)
    radius = cut * (1 + rng.uniform(-3e-16, 3e-16, n - 1))
    x = np.zeros((3, n))
    x[0], x[1] = 0.37, 0.11
    x[0, 1:] += radius * np.cos(angle)
    x[1, 1:] += radius * np.sin(angle)
    ranges = Ranges(group_of=np.zeros(n, dtype=np.int64), first=np.array([0, 1]), ranges=np.array([[0, n]]))
    d = x[:2, :, None] - x[:2, None, :]
    cut_ij = np.maximum(reach[:, None], reach[None, :]) + slack[:, None] + slack[None, :]
    want = d[0] * d[0] + d[1] * d[1] < cut_ij * cut_ij
    assert 0 < want[0].sum() < n   # the cut really splits particle 0's ring
    before = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            lists = neighbour_lists(ranges, x, reach, slack, 2)
            for i in range(0, n, 7):
                got = lists.neighbours[lists.first[i]:lists.first[i + 1]]
                assert np.array_equal(got, np.flatnonzero(want[i])), (threads, i)
    finally:
        numba.set_num_threads(before)
