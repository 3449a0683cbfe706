"""The collapse settles into the exact toy star; thread count never changes a bit of the result."""
import h5py
import numba
import numpy as np
import pytest

from sphsim.analysis.exact import profile_l1_error
from sphsim.run.simulation import Simulation

from helpers import scene


def settled_error(dim, n, dt, seed=0):
    sim = Simulation(scene(dim=dim, particles={"n": n, "seed": seed}, time={"dt": dt}))
    while not sim.finished:
        sim.advance()
    S = sim.state
    r = np.sqrt((S.x**2).sum(axis=0))
    return profile_l1_error(r, S.rho, sim.derived.lam, sim.scene.eos.k, sim.scene.eos.n,
                            sim.derived.radius)


def test_lecture_collapse_converges_to_the_analytic_profile():
    """2D, the lecture's table (dt = 0.04, t = 20, h = 0.04/sqrt(N/1000), truncated Gaussian).

    Measured relative L1 density error (r < 0.8 R), seeds 0-2: N = 100: 1.76-1.79%,
    N = 400: 0.42-0.46%, N = 1600: 0.082-0.091%, i.e. error ~ N^-1.1.
    """
    errors = [settled_error(2, n, 0.04) for n in (100, 400, 1600)]
    assert errors[0] < 0.025
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3


@pytest.mark.parametrize("dim, dt, sizes, bound", [
    # 1D needs dt below the lecture's 0.04 (its h is smaller; see the Courant warning).
    # Measured: N = 50: 0.38%, N = 200: 0.023%.
    (1, 0.01, (50, 200), 0.006),
    # Measured: N = 200: 2.1%, N = 1600: 0.75%.
    (3, 0.04, (200, 1600), 0.03),
])
def test_collapse_converges_in_1d_and_3d(dim, dt, sizes, bound):
    coarse, fine = (settled_error(dim, n, dt) for n in sizes)
    assert coarse < bound
    assert fine < coarse / 2.5


def run_with_threads(threads, directory):
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        sim = Simulation(scene(dim=2, particles={"n": 400}, time={"t_end": 2.0},
                               output={"every": 0.5}))
        return sim.run(directory)["snapshots"]
    finally:
        numba.set_num_threads(before)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
def test_one_and_two_threads_give_bitwise_identical_snapshots(tmp_path):
    one = run_with_threads(1, tmp_path / "one")
    two = run_with_threads(2, tmp_path / "two")
    assert len(one) == len(two) == 5
    for a, b in zip(one, two):
        with h5py.File(a) as fa, h5py.File(b) as fb:
            for name in fa["PartType0"]:
                assert np.array_equal(fa["PartType0"][name][()], fb["PartType0"][name][()]), name
    diag_one = (tmp_path / "one" / "diagnostics.csv").read_text()
    assert diag_one == (tmp_path / "two" / "diagnostics.csv").read_text()
