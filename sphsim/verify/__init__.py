"""Verification: SPH against exact solutions, case by case, and the lecture's own claims.

`cases`: the cases `sphsim verify` runs (static stars, modes, breathing, Sod); `lecture`: the
lecture's sections 02-03 (particle approximation, the 1977 and 1982 equations, energy forms);
`approximation`: the lecture's particle estimate and gradient operators; `report`: the rows,
table and CSV every case reports in.

May import: `sphsim.viz`, `sphsim.run` and everything below. Independent of `sphsim.sweep`.
"""
