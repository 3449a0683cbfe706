"""sphsim: Smoothed Particle Hydrodynamics for the command line (toy stars, numba cell lists)."""

__version__ = "0.1.0"

# Rendering and yt (issue 15), imported on first use so `import sphsim` stays light.
_LAZY = {"render": "sphsim.rendering", "yt_load": "sphsim.interop", "render_figure": "sphsim.figures",
         "diagnostics_figure": "sphsim.figures"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'sphsim' has no attribute {name!r}")
