"""Figures without pyplot: the library never picks or changes matplotlib's backend.

A matplotlib Figure made directly (not through pyplot) belongs to no backend and no pyplot
state, so drawing one neither opens a window nor breaks a notebook's inline figures; savefig
renders it with Agg. The CLI picks its own non-interactive backend (sphsim.cli._agg).
"""
import os
from pathlib import Path


def _figure_class():
    from matplotlib.figure import Figure

    class ShownFigure(Figure):
        """A Figure that Jupyter shows as PNG whether or not pyplot's inline backend is active
        yet (it registers its PNG formatter only once pyplot has drawn)."""

        def _repr_png_(self):
            import io

            buffer = io.BytesIO()
            self.savefig(buffer, format="png", dpi=90)
            return buffer.getvalue()

    return ShownFigure


def subplots(nrows=1, ncols=1, figsize=None, squeeze=True, constrained_layout=True, **kwargs):
    """(Figure, axes) like pyplot.subplots, with no pyplot: nothing to close afterwards."""
    global _FIGURE
    if _FIGURE is None:
        _FIGURE = _figure_class()
    fig = _FIGURE(figsize=figsize, layout="constrained" if constrained_layout else None)
    return fig, fig.subplots(nrows, ncols, squeeze=squeeze, **kwargs)


_FIGURE = None


# Figure formats by file suffix: the bytes written are those the name promises.
FIGURE_FORMATS = {".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".pdf": "pdf", ".svg": "svg"}


def save(fig, path, dpi=110):
    """Save `fig` at `path` atomically (temporary name, then rename) in the format its suffix
    names (PNG when it has none); returns the path. ValueError for an unknown suffix."""
    path = Path(path)
    fmt = FIGURE_FORMATS.get(path.suffix.lower(), "png" if not path.suffix else None)
    if fmt is None:
        raise ValueError(f"{path}: unknown figure format {path.suffix!r} (use {', '.join(FIGURE_FORMATS)})")
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=dpi, format=fmt)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
