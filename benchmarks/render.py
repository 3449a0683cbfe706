"""Time sphsim.render on 1e6 particles at 1024^2 pixels (target: under 2 s on 2 threads).

A 2D uniform square of N particles, h = 1.2 (A/N)^(1/2) (about 18 neighbours in 2h, the
cubic spline's usual count), and a 3D column of a uniform cube at the same N. Prints one JSON
line per case: best and median wall time of `--repeat` renders after one warm-up call
(which also loads or compiles the numba cache), the CPU time per thread of the best render
(what the wall time would be on idle cores), and the load average.

    OMP_WAIT_POLICY=passive python benchmarks/render.py --threads 2
"""
import argparse
import json
import os
import time

import numba
import numpy as np

from sphsim.viz.rendering import kernel_table, render_arrays


def case(dim, n, pixels, repeat, rng):
    x, y = rng.random(n), rng.random(n)
    h = np.full(n, 1.2 * n ** (-1.0 / dim))
    dz = np.zeros(n)
    table = kernel_table("cubic_spline", 2, "point") if dim == 2 else kernel_table("cubic_spline", 3, "column")
    args = (x, y, dz, h, np.full(n, 1.0 / n), table, 2.0, (0.0, 1.0, 0.0, 1.0), pixels, pixels)
    start = time.perf_counter()
    image = render_arrays(*args)
    first = time.perf_counter() - start
    times, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        render_arrays(*args)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return dict(case=f"{dim}D" if dim == 2 else "3D column", n=n, pixels=pixels,
                threads=numba.get_num_threads(), h_over_pixel=float(h[0] * pixels),
                first_call_s=round(first, 3), best_s=round(min(times), 3),
                median_s=round(float(np.median(times)), 3),
                cpu_s_per_thread=round(min(cpu) / numba.get_num_threads(), 3),
                mass_in_image=float(image.sum() / pixels**2), load=os.getloadavg()[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--pixels", type=int, default=1024)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    rng = np.random.default_rng(0)
    for dim in (2, 3):
        print(json.dumps(case(dim, args.n, args.pixels, args.repeat, rng)), flush=True)


if __name__ == "__main__":
    main()
