"""Initial conditions, by the name a scene gives in `scene`.

A scene module defines::

  SECTIONS                     the config sections only it reads (others' are refused)
  derive(scene) -> Derived     values the config leaves implicit (lambda, smoothing length, ...)
  mean_spacing(scene)          (V/N)^(1/d) of the start: h / it is the eta of the fixed-h rule
  initial_state(scene, derived, relax) -> (Particles, {file name: (Particles, parameters)})
                               the start state, and extra snapshots to save with the run;
                               relax(scene) -> (Particles, parameters) runs a scene to its end
                               (sphsim.run hands it in: a star relaxed before t = 0)
  parameters(scene, derived)   optional: the derived values a run stores (default below)

and here: derive(scene), parameters(scene, derived). Modules are found by name (SCENES), so
this registry imports none of them: sphsim.scene.config asks it which scenes and sections
exist, and the scene modules import the config.
"""
import importlib

SCENES = {
    "toy_star": "sphsim.scene.toy_star",
    "collision": "sphsim.scene.collision",
    "shock_tube": "sphsim.scene.shock_tube",
    "gresho": "sphsim.scene.gresho",
    "sedov": "sphsim.scene.sedov",
    "noh": "sphsim.scene.noh",
    "kelvin_helmholtz": "sphsim.scene.kelvin_helmholtz",
    "polytrope": "sphsim.scene.polytrope",
    "evrard": "sphsim.scene.evrard",
}

ALL_SECTIONS = ("particles", "star", "initial", "perturbation", "star1", "star2", "collision",
                "shock_tube", "sedov", "noh")


def scene_module(name):
    """The module of scene `name` (a key of SCENES)."""
    return importlib.import_module(SCENES[name])


def derive(scene):
    """The values the scene leaves implicit (lambda, h, the exact star): no particles, no forces."""
    return scene_module(scene.scene).derive(scene)


def parameters(scene, derived):
    """{dotted key: value} a run stores beside the scene: the lambda and h it uses (and the rule
    they came from), the exact star it settles into, and the scene's own extras (Derived.extra).
    A scene module may replace these with a `parameters(scene, derived)` hook of its own."""
    module = scene_module(scene.scene)
    if hasattr(module, "parameters"):
        return module.parameters(scene, derived)
    return {"toy_gravity.lambda": derived.lam, "toy_gravity.lambda_rule": str(scene.toy_gravity.lam),
            "kernel.h": derived.h, "kernel.h_rule": str(scene.kernel.h),
            "exact.lambda": derived.lam, "exact.radius": derived.radius, "exact.mass": derived.mass,
            "exact.k": scene.eos.k, "exact.n": scene.eos.n, **derived.extra}
