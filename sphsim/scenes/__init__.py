"""Initial conditions, by the name a scene gives in `scene`.

A scene module defines
  SECTIONS                     the config sections only it reads (others' are refused)
  derive(scene) -> Derived     values the config leaves implicit (lambda, smoothing length, ...)
  mean_spacing(scene)          (V/N)^(1/d) of the start: h / it is the eta of the fixed-h rule
  initial_state(scene, derived) -> (Particles, {file name: (Particles, parameters)})
                               the start state, and extra snapshots to save with the run
  parameters(scene, derived)   optional: the derived values a run stores (default below)

and here: derive(scene), load_scene(name or path, overrides), scene_from_parameters(stored).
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


def load_scene(name_or_path, overrides=None):
    """The validated Scene of a shipped scene name (`collapse`, `sod`, ...) or a YAML file, with
    `overrides` applied: a dict {dotted key: value} or a list of "KEY=VALUE" strings (values
    parsed as YAML), checked exactly as `sphsim run --set` checks them. ConfigError otherwise."""
    import json

    from sphsim import config

    if isinstance(overrides, dict):
        overrides = [f"{key}={json.dumps(value, default=str)}" for key, value in overrides.items()]
    path = config.find_file(str(name_or_path), "configs", "config file", "scenes")
    return config.load_scene(path, list(overrides or ()))


# Values a run stores resolved, and the key that keeps the rule they came from.
_RULES = {"toy_gravity.lambda": "toy_gravity.lambda_rule", "kernel.h": "kernel.h_rule",
          "kernel.neighbours": "kernel.neighbours_rule"}


def scene_from_parameters(parameters):
    """The Scene a snapshot's stored parameters (the resolved scene, sphsim.io) describe."""
    from sphsim.config import UNSET, dotted_keys, scene_from_dict

    known, data = set(dotted_keys()), {}
    for key, value in parameters.items():
        if key in known:
            *parents, leaf = key.split(".")
            node = data
            for part in parents:
                node = node.setdefault(part, {})
            node[leaf] = _as_given(parameters.get(_RULES.get(key)), value)
    if parameters.get("kernel.neighbours_rule", UNSET) != UNSET:
        data.get("variable_h", {}).pop("eta", None)   # the count set it; giving both is refused
    return scene_from_dict(data)


def _as_given(rule, value):
    """What the scene gave for a key stored as `value`, resolved from `rule` ('auto', 'none', a
    number as text, or another key's name; None where the key has no rule)."""
    from sphsim.config import AUTO, UNSET

    if rule in (AUTO, UNSET):
        return rule
    try:
        return float(rule)
    except (TypeError, ValueError):
        return value
