"""The engine: what one step computes, all of it compiled with numba.

Holds the particle state (`particles`), one force evaluation (`forces`), the effect seam and its
generated loop drivers (`scheme`), the time integrators (`integrators`), and the seams below
them, each with one small interface: `kernels/`, `neighbours/` (the search knows nothing of
physics), `smoothing/` (fixed or adaptive h behind one traversal), `physics/` (one effect or EOS
a module), `gravity/` (self-gravity: a tree walk over the kd-tree, or the direct sum), and
`corrected` (the integral approach's corrected gradients, where a scene names them). `jit` is the one place numba's options live; `compiler` the compile servers that
give a first run the cached machine code; `child` starts those children.

May import: `sphsim.analysis` (exact values a term needs) and `sphsim.errors`; nothing above.
"""
