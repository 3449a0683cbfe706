"""The effect seam: only the effects a scene names are in the compiled loops, and they are cached."""
import json
import os
import subprocess
import sys

import numpy as np

from sphsim.scheme import generate_source
from sphsim.simulation import Simulation

from helpers import scene

PROBE = """
import json, sys
from sphsim.config import scene_from_dict
from sphsim.simulation import Simulation
sim = Simulation(scene_from_dict({"effects": %s, "particles": {"n": 50}}))
sim.advance()
loops = [sim.forces.module.density.pick(), sim.forces.module.accelerations]   # density has twins (sphsim._jit.Twins)
print(json.dumps({
    "effect_modules": sorted(m for m in sys.modules if m.startswith("sphsim.physics.")),
    "hits": sum(sum(f.stats.cache_hits.values()) for f in loops),
    "misses": sum(sum(f.stats.cache_misses.values()) for f in loops),
}))
"""


def probe(effects, cache_dir):
    env = dict(os.environ, SPHSIM_CACHE_DIR=str(cache_dir))
    out = subprocess.run([sys.executable, "-c", PROBE % json.dumps(effects)], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_effects_not_named_are_never_imported_and_second_process_hits_the_cache(tmp_path):
    assert not list(tmp_path.rglob("*.nbi"))
    first = probe(["pressure"], tmp_path)
    assert first["effect_modules"] == ["sphsim.physics.polytropic", "sphsim.physics.pressure"]
    # The scheme was compiled in this first process's compile server (sphsim/compile.py), which
    # wrote numba's cache; the process itself then loaded it from there, like every later one.
    assert list(tmp_path.rglob("*.nbi")) and first["misses"] == 0 and first["hits"] >= 2
    second = probe(["pressure"], tmp_path)
    assert second["misses"] == 0 and second["hits"] >= 2


def test_generated_loops_call_only_the_named_terms():
    source = generate_source("cubic_spline", 2, ["toy_gravity"], None)
    accelerations = source.split("def accelerations")[1]
    assert "from sphsim.physics.toy_gravity import term as term0" in source
    assert "term0(i, S, prm0)" in accelerations
    assert "pressure" not in source and "damping" not in source
    assert "def equation_of_state" not in source
    # Without a pair term the accelerations loop has no neighbour loop at all.
    assert "rows[c, r, 0]" not in accelerations


def test_a_scene_without_damping_computes_no_damping():
    base = dict(dim=2, particles={"n": 100}, time={"dt": 0.01})
    damped = Simulation(scene(effects=["pressure", "toy_gravity", "damping"], **base))
    free = Simulation(scene(effects=["pressure", "toy_gravity"], **base))
    for sim in (damped, free):
        sim.state.v[0] += 1.0
        sim.state = sim.forces(sim.state)
    order = lambda sim: np.argsort(sim.state.ids)
    diff = damped.state.a[:, order(damped)] - free.state.a[:, order(free)]
    # The only difference is -nu v = -1.0 along x.
    np.testing.assert_allclose(diff[0], -1.0, rtol=1e-12)
    np.testing.assert_allclose(diff[1], 0.0, atol=1e-12)
