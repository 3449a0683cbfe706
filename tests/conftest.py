import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))   # helpers.py, naive.py

CONFIGS = Path(__file__).resolve().parent.parent / "configs"


@pytest.fixture(scope="session")
def short_run(tmp_path_factory):
    """One short collapse run through the library (N = 200, t = 0..2), shared by read-only tests."""
    from sphsim.run.simulation import Simulation
    from sphsim.scene.config import load_scene

    out = tmp_path_factory.mktemp("run")
    scene = load_scene(CONFIGS / "collapse.yaml",
                       ["particles.n=200", "time.t_end=2", "output.every=0.5", f"output.dir={out}"])
    sim = Simulation(scene)
    summary = sim.run(out)
    return sim, summary
