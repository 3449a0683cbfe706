"""Opening sphsim snapshots in other tools: yt (and a pandas DataFrame for sarracen & co.).

    ds = sphsim.yt_load("output/collapse/snapshot_0020.h5")

yt's GADGET HDF5 frontend reads no units or domain from a file's header: without arguments it
assumes GADGET's cosmological units (kpc, 1e10 Msun/h) and the domain [0, BoxSize]^3, which
leaves out a star centred on the origin. yt_load passes what the frontend honours instead:

- unit_base of 1 cm, 1 g, 1 cm/s, so every number yt shows is the scene's code units (the
  unit labels read cgs; `ds.length_unit` is 1 cm);
- bounding_box: the particles' bounding cube padded by the largest support radius, so every
  particle and all of its kernel lie inside the (periodic) domain;
- kernel_name: yt's name for the run's kernel. SmoothingLength in the file is the support
  radius (see sphsim.io.snapshot), which is what yt's kernels take. yt has the cubic spline ("cubic") and
  Wendland C2 ("wendland2"); runs with another kernel are opened with yt's cubic spline of the
  same support radius, and a warning says so.

Any keyword given to yt_load overrides these and goes on to yt.load.
"""
import warnings

import numpy as np

YT_KERNELS = {"cubic_spline": "cubic", "wendland_c2": "wendland2"}
CODE_UNITS = {"length": (1.0, "cm"), "mass": (1.0, "g"), "velocity": (1.0, "cm/s")}
BOX_MARGIN = 1.01   # a little room past the outermost kernel, so no particle sits on the edge


def yt_load(path, **kwargs):
    """yt.load(path) with the scene's code units, a domain holding every particle and the
    run's kernel; keywords override those and are passed on to yt.load."""
    import yt

    from sphsim.io.snapshot import kernel_support, read_snapshot

    snap = read_snapshot(path)
    kernel, support = kernel_support(snap.parameters)
    if "kernel_name" not in kwargs and kernel not in YT_KERNELS:
        warnings.warn(f"yt has no {kernel} kernel: {path} is opened with yt's cubic spline of "
                      "the same support radius", stacklevel=2)
    kwargs.setdefault("kernel_name", YT_KERNELS.get(kernel, "cubic"))
    kwargs.setdefault("unit_base", dict(CODE_UNITS))
    kwargs.setdefault("bounding_box", bounding_box(snap.data["x"], support * snap.data["h"]))
    return yt.load(str(path), **kwargs)


def bounding_box(x, radius):
    """[[lo, hi]] * 3: the cube around positions x (3, N) padded by the largest radius."""
    lo = (x - radius).min(axis=1)
    hi = (x + radius).max(axis=1)
    centre, half = 0.5 * (lo + hi), 0.5 * BOX_MARGIN * float((hi - lo).max())
    half = half if half > 0 else 1.0
    return np.column_stack([centre - half, centre + half]).tolist()
