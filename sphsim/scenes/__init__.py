"""Initial conditions, by the name a scene gives in `scene`.

A scene module defines
  SECTIONS                     the config sections only it reads (others' are refused)
  derive(scene) -> Derived     values the config leaves implicit (lambda, smoothing length, ...)
  mean_spacing(scene)          (V/N)^(1/d) of the start: h / it is the eta of the fixed-h rule
  initial_state(scene, derived) -> (Particles, {file name: (Particles, parameters)})
                               the start state, and extra snapshots to save with the run
"""
import importlib

SCENES = {
    "toy_star": "sphsim.scenes.toy_star",
    "collision": "sphsim.scenes.collision",
    "shock_tube": "sphsim.scenes.shock_tube",
}

ALL_SECTIONS = ("particles", "star", "initial", "perturbation", "star1", "star2", "collision",
                "shock_tube")


def scene_module(name):
    """The module of scene `name` (a key of SCENES)."""
    return importlib.import_module(SCENES[name])
