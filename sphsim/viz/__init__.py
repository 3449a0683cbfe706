"""Pictures: rendered maps, figures, the end-of-run plot and movies (matplotlib, no pyplot state).

`rendering`: SPH-interpolated maps and slices (sphsim.render); `figures`: render and diagnostics
figures; `plotting`: a snapshot against its exact solution; `movie`, `render_movie`: movies,
through `encode`; `figure_helper`: the end-of-run figure drawn beside a run; `_figure`: Figures
without pyplot.

May import: `sphsim.run` (a run folder's files), `sphsim.scene`, `sphsim.io`, `sphsim.engine`,
`sphsim.analysis`, `sphsim.errors`.
"""
