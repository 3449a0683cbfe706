"""Whole-process time of every shipped scene, this tree alternated with another commit's.

    python benchmarks/scene_timing.py --against COMMIT [--repeats 3] [--scenes collapse,sod] [--cold 2]

Each scene runs as a user runs it (`python -m sphsim.cli run SCENE`, the figure included), each code
from a copy of its own (this tree's sphsim/ is copied first, so editing it meanwhile changes
nothing), so the two never share numba's cache or the generated drivers. Cached:
after one untimed run of each code; cold (--cold N): N runs each with empty caches. The two codes
alternate run by run, so a change in the machine's load falls on both. Prints one JSON line per
scene and a table: best and median wall seconds, this tree's best over the other's, and the same
ratio of CPU seconds (the run and its children), steadier than wall time on a shared machine.
"""
import argparse
import io
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from machine_load import check_load  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SCENES = sorted(p.stem for p in (ROOT / "sphsim" / "configs").glob("*.yaml"))


def unpack(commit, folder):
    """The sphsim package of `commit` in `folder`."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", commit, "sphsim"],
                             capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    return folder


def children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_run(tree, scene, work, cache):
    """(wall, CPU) seconds of one `sphsim run` of `scene` with the sphsim in `tree` (CPU: the run,
    its compile servers and figure helper, all children that have ended)."""
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=f"{cache}/numba",
               SPHSIM_CACHE_DIR=f"{cache}/sphsim", MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "sphsim.cli", "run", scene, "-o", str(work / "out"), "--overwrite"]
    started, cpu = time.perf_counter(), children_cpu()
    done = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - started, children_cpu() - cpu
    if done.returncode != 0:
        raise SystemExit(f"{scene} failed with {tree}: {done.stderr.strip().splitlines()[-1:]}")
    return wall, cpu


def compare(trees, scene, repeats, cold, work):
    """{label: {"cached": [(wall, cpu)...], "cold": [...]}} for one scene, the codes alternated."""
    times = {label: {"cached": [], "cold": []} for label in trees}
    for k in range(cold):
        for label, tree in trees.items():
            times[label]["cold"].append(timed_run(tree, scene, work, work / f"cold-{label}-{scene}-{k}"))
    for label, tree in trees.items():   # one untimed run fills each code's cache
        timed_run(tree, scene, work, work / f"cache-{label}")
    for _ in range(repeats):
        for label, tree in trees.items():
            times[label]["cached"].append(timed_run(tree, scene, work, work / f"cache-{label}"))
    return times


def summary(times):
    out = {}
    for kind, runs in times.items():
        if runs:
            wall, cpu = zip(*runs)
            out[kind] = {"best": round(min(wall), 3), "median": round(statistics.median(wall), 3),
                         "cpu_best": round(min(cpu), 3), "cpu_median": round(statistics.median(cpu), 3)}
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", required=True, help="the commit to compare with (e.g. main~3)")
    parser.add_argument("--repeats", type=int, default=3, help="cached runs of each code per scene")
    parser.add_argument("--cold", type=int, default=0, help="cold runs (empty caches) of each code per scene")
    parser.add_argument("--scenes", default=",".join(SCENES))
    args = parser.parse_args()
    load = check_load("scene_timing")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        this = work / "this"
        shutil.copytree(ROOT / "sphsim", this / "sphsim", ignore=shutil.ignore_patterns("__pycache__"))
        trees = {"this": this, "other": unpack(args.against, work / "other")}
        for scene in args.scenes.split(","):
            times = compare(trees, scene, args.repeats, args.cold, work)
            row = dict(scene=scene, against=args.against, **{k: summary(v) for k, v in times.items()},
                       load_1min_before=load["load_1min"], load_1min_after=round(os.getloadavg()[0], 2))
            rows.append(row)
            print(json.dumps(row), flush=True)
    print(f"\n{'scene':<22} {'kind':<7} {'this best':>10} {'other best':>11} {'ratio':>6} "
          f"{'this median':>12} {'other median':>13} {'CPU ratio (best)':>17}")
    for row in rows:
        for kind in ("cold", "cached"):
            if kind in row["this"]:
                t, o = row["this"][kind], row["other"][kind]
                print(f"{row['scene']:<22} {kind:<7} {t['best']:>10.3f} {o['best']:>11.3f} "
                      f"{t['best'] / o['best']:>6.3f} {t['median']:>12.3f} {o['median']:>13.3f} "
                      f"{t['cpu_best'] / o['cpu_best']:>17.3f}")


if __name__ == "__main__":
    main()
