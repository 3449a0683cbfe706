"""Files: snapshots and their integrity, and other codes' readers.

`snapshot`: the HDF5 snapshot (GADGET/SWIFT layout) written and read; `integrity`: its
checksums and the checked reads a run resumes from; `interop`: yt.

May import: `sphsim.engine` (a kernel's support for a reader), `sphsim.analysis`,
`sphsim.errors`.
"""
