"""The box a scene lives in: `box.lo`, `box.hi` and the periodic axes, resolved for the engine.

A scene module may define ``box(scene) -> (lo, hi, axes)``, its own box (a periodic scene's
unit square); the `box` section overrides any part of it. Only the periodic axes reach the
engine (sphsim.engine.neighbours.Box); an open axis has no wall, the particles go where they go.
"""
import numpy as np

from sphsim.engine import kernels
from sphsim.engine.neighbours import Box
from sphsim.errors import ConfigError
from sphsim.scene.registry import scene_module
from sphsim.scene.schema import AUTO

AXES = ("x", "y", "z")


def scene_box(scene):
    """(lo, hi, periodic axis names) of the scene: its module's own box under the `box` keys."""
    module = scene_module(scene.scene)
    lo, hi, axes = module.box(scene) if hasattr(module, "box") else ((), (), ())
    cfg = scene.box
    lo = cfg.lo or tuple(lo)
    hi = cfg.hi or tuple(hi)
    axes = tuple(axes) if cfg.periodic == AUTO else tuple(cfg.periodic)
    return lo, hi, axes


def resolved_box(scene):
    """The engine's Box for the scene's periodic axes, or None where none wraps; ConfigError for
    bounds that do not describe a box in the scene's dimension."""
    lo, hi, axes = scene_box(scene)
    if not axes:
        return None
    if "self_gravity" in scene.effects:   # the tree has no periodic images (Ewald sums): refused
        raise ConfigError(f"effects: self_gravity needs an open box (no periodic images); this scene wraps "
                          f"along {', '.join(axes)} (set box.periodic: [] to open it)")
    d = scene.dim
    for name in axes:
        if AXES.index(name) >= d:
            raise ConfigError(f"box.periodic: axis {name} is beyond a {d}D scene's axes ({', '.join(AXES[:d])})")
    if len(lo) != d or len(hi) != d:
        raise ConfigError(f"box.lo, box.hi: a periodic box needs {d} bounds each (got {len(lo)} and {len(hi)})")
    for k in range(d):
        if not hi[k] > lo[k]:
            raise ConfigError(f"box.hi: {AXES[k]} = {hi[k]:g} must be above box.lo's {lo[k]:g}")
    period = np.zeros(3)
    for name in axes:
        k = AXES.index(name)
        period[k] = hi[k] - lo[k]
    return Box(lo=np.array(list(lo) + [0.0] * (3 - d), dtype=np.float64), period=period)


def check_supports(scene, box, h_largest, what):
    """A periodic side must hold two kernel supports of the largest h (each pair then has one
    minimum image): ConfigError naming the side and `what` set that h."""
    if box is None:
        return
    support = kernels.kernel_module(scene.kernel.kind).SUPPORT * h_largest
    for k in box.axes:
        if box.period[k] < 2.0 * support:
            raise ConfigError(f"box: the periodic side along {AXES[k]} ({box.period[k]:.6g}) is under two kernel "
                              f"supports ({2.0 * support:.6g}, {what}); use more particles or a larger box")
