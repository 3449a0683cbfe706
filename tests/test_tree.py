"""The kd-tree neighbour search against brute force: h over 1000x, coincident particles, a particle
far away, a dense clump; and what each particle's candidates cost against its own neighbours."""
import numpy as np
import pytest

from sphsim.neighbours.tree import build_tree, candidate_ranges, node_limits

SUPPORT = 2.0


def padded(points):
    x = np.zeros((3, points.shape[1]))
    x[: points.shape[0]] = points
    return x


def candidates(x, h, dim, symmetric=True):
    """(tree, positions and h in tree order, candidate index array of each particle)."""
    tree = build_tree(x, h, dim)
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
    from sphsim.neighbours.cell_list import CellListError

    with pytest.raises(CellListError, match="non-finite"):
        build_tree(padded(np.array([[0.0, np.nan, 1.0]])), np.ones(3), 1)
