"""Frames of a matplotlib Figure written to a movie file, atomically: the encoder both the
particle movie (sphsim.viz.movie) and the rendered one (sphsim.viz.render_movie) use."""
import os
from pathlib import Path


def encode(fig, path, writer_cls, fps, draw, count, on_frame=None):
    """Write `count` frames of `fig` to `path` atomically (temporary name, then rename);
    draw(k) sets frame k up before it is grabbed, on_frame(k + 1) follows each. Returns path."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        with writer_cls(fps=fps).saving(fig, str(tmp), dpi=90) as writer:
            for k in range(count):
                draw(k)
                writer.grab_frame()
                if on_frame is not None:
                    on_frame(k + 1)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
