"""Small builders shared by the tests."""
from sphsim.scene.config import scene_from_dict


def scene(**sections):
    """A Scene from keyword sections, e.g. scene(dim=1, particles={'n': 50})."""
    return scene_from_dict(sections)


def unpermute(S, array):
    """`array` (particle axis last) back in particle-ID order."""
    return array[..., S.ids.argsort()]


def cli(*args, **kwargs):
    """`python -m sphsim.cli ARGS` as a real process (signals, locks, kills)."""
    import subprocess
    import sys

    return subprocess.Popen([sys.executable, "-m", "sphsim.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def wait_for(path, timeout=60):
    """Wait until `path` exists (a run has got that far), at most `timeout` seconds."""
    import time

    deadline = time.time() + timeout
    while not path.exists():
        assert time.time() < deadline, f"{path} never appeared"
        time.sleep(0.02)


def perturbed_disc(radius, count, seed, jitter=0.1):
    """(2, ~count) points of a square lattice inside a disc of `radius` (spacing for `count`
    points), each moved by up to `jitter` spacings: a star without a random cloud's clumps."""
    import numpy as np

    a = radius * np.sqrt(np.pi / count)
    grid = np.arange(-radius, radius + a, a)
    pts = np.stack(np.meshgrid(grid, grid)).reshape(2, -1)
    pts = pts[:, np.hypot(*pts) < radius]
    return pts + np.random.default_rng(seed).uniform(-jitter, jitter, pts.shape) * a
