"""Initial conditions, by the name a scene gives in `scene`.

A scene module defines derive(scene) -> Derived (values the config leaves implicit: lambda,
particle mass, smoothing length) and initial_state(scene, derived) -> Particles.
"""
import importlib

SCENES = {
    "toy_star": "sphsim.scenes.toy_star",
}


def scene_module(name):
    """The module of scene `name` (a key of SCENES)."""
    return importlib.import_module(SCENES[name])
