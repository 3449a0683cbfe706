"""An everyday machine: the first run bitwise equal to later ones, the thread policy, and the
small promises of the command line (figure formats, help texts, the Courant hint)."""
import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.cli.run_scene import _load
from sphsim.run.threads import SERIAL_BELOW, default_threads

from conftest import CONFIGS

SHORT = ["--set", "time.t_end=2", "--set", "output.every=1"]


# `sphsim run ...` in a process that prints, last, how many compile servers it started.
_COUNTING_SERVERS = """
import sys, sphsim.engine.compiler as c
started = []
init = c._Server.__init__
c._Server.__init__ = lambda self: (started.append(1), init(self))[1]
sys.argv = ["sphsim"] + sys.argv[1:]
try:
    from sphsim.cli import main
    main()
finally:
    print("servers started:", len(started))
"""


def _run(out, env, cwd=None, prelude=""):
    cmd = [sys.executable, "-c", prelude + _COUNTING_SERVERS, "run", "collapse", *SHORT, "-o", str(out), "--no-plot",
           "--overwrite"]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=cwd)
    servers = done.stdout.splitlines()[-1]
    assert done.returncode == 0, done.stderr
    return {p.name: p.read_bytes() for p in sorted(out.glob("snapshot_*.h5"))}, servers


def test_first_run_on_a_machine_is_bitwise_the_second(tmp_path):
    """Cold caches (fresh numba and scheme caches): the first process compiles, the second loads
    from the cache; the snapshot files agree byte for byte (numba alone: accelerations differ)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), SPHSIM_CACHE_DIR=str(tmp_path / "sphsim"))
    env.pop("SPHSIM_COMPILE", None)
    first, first_servers = _run(tmp_path / "out", env)   # the same folder: output.dir is in every snapshot
    second, second_servers = _run(tmp_path / "out", env)
    assert len(first) == 3 and first == second
    # The first compiled in servers; the second, with everything cached, started none (a warm
    # run that started two anyway paid ~1 s of CPU for their numba imports).
    assert first_servers == "servers started: 2" and second_servers == "servers started: 0"


def test_first_run_is_bitwise_the_second_from_a_folder_holding_another_sphsim(tmp_path):
    """Run where the working directory holds another sphsim package (a clone of the repository
    with sphsim installed from it): the compile servers import this one, not that one (with
    `python -m`, their working directory came first and they compiled the other copy's files)."""
    import sphsim

    decoy = tmp_path / "clone"
    (decoy / "sphsim").mkdir(parents=True)
    (decoy / "sphsim" / "__init__.py").write_text("raise ImportError('the decoy sphsim was imported')\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), SPHSIM_CACHE_DIR=str(tmp_path / "sphsim"))
    env.pop("SPHSIM_COMPILE", None)
    env.pop("PYTHONPATH", None)
    # this process's sphsim first, the decoy (the working directory) after it, as an installed
    # sphsim run from a clone sees them
    prelude = f"import sys; sys.path[0:1] = [{str(Path(sphsim.__file__).parent.parent)!r}, '']\n"
    first, first_servers = _run(tmp_path / "out", env, cwd=decoy, prelude=prelude)
    second, second_servers = _run(tmp_path / "out", env, cwd=decoy, prelude=prelude)
    assert len(first) == 3 and first == second
    assert first_servers == "servers started: 2" and second_servers == "servers started: 0"


def test_a_first_simulation_from_python_compiles_in_two_servers_at_once(tmp_path):
    """sphsim.Simulation on a cold machine (a notebook's first run) shares its compilation
    between two compile servers, as `sphsim run` does (it had one server compile each function
    in turn: 7.25 s to a first collapse run, 4.6-5.3 s now)."""
    code = (_COUNTING_SERVERS.split("sys.argv")[0] + "import sphsim\n"
            "sphsim.Simulation(sphsim.load_scene('collapse', {'time.t_end': 0.2}))\n"
            "print('servers started:', len(started))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), SPHSIM_CACHE_DIR=str(tmp_path / "sphsim"))
    env.pop("SPHSIM_COMPILE", None)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "servers started: 2"


def test_importing_sphsim_makes_openmp_wait_passively_unless_told_otherwise():
    code = "import os, sphsim; print(os.environ.get('OMP_WAIT_POLICY'))"
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    out = lambda e: subprocess.run([sys.executable, "-c", code], env=e, capture_output=True, text=True).stdout.strip()
    assert out(env) == "PASSIVE"
    assert out(dict(env, OMP_WAIT_POLICY="active")) == "active"
    assert out(dict(env, GOMP_SPINCOUNT="1000")) == "None"   # a spin count chosen: left alone


def test_default_threads_one_for_small_scenes_all_cores_otherwise_and_threads_overrides():
    assert default_threads(100, 2) == 1 and default_threads(SERIAL_BELOW, 2) == 2
    before = numba.get_num_threads()
    try:
        _load(str(CONFIGS / "collapse.yaml"), (), None, None)          # N = 100
        assert numba.get_num_threads() == 1
        _load(str(CONFIGS / "collapse.yaml"), ("particles.n=5000",), None, None)
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
        _load(str(CONFIGS / "collapse.yaml"), (), None, numba.config.NUMBA_NUM_THREADS)
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    finally:
        numba.set_num_threads(before)


@pytest.fixture(scope="module")
def snapshot(tmp_path_factory):
    out = tmp_path_factory.mktemp("plot")
    result = CliRunner().invoke(main, ["run", "collapse", "--set", "time.t_end=0.08", "-o", str(out), "--no-plot"])
    assert result.exit_code == 0, result.output
    return sorted(out.glob("snapshot_*.h5"))[-1]


def test_plot_writes_the_format_its_name_says_and_refuses_unknown_ones(snapshot, tmp_path):
    for name, magic in (("x.jpg", b"\xff\xd8\xff"), ("x.JPEG", b"\xff\xd8\xff"), ("x.png", b"\x89PNG"),
                        ("x.pdf", b"%PDF")):
        result = CliRunner().invoke(main, ["plot", str(snapshot), "-o", str(tmp_path / name)])
        assert result.exit_code == 0, result.output
        assert (tmp_path / name).read_bytes().startswith(magic), name
    result = CliRunner().invoke(main, ["plot", str(snapshot), "-o", str(tmp_path / "x.bmp")])
    assert result.exit_code == 2 and "unknown figure format '.bmp'" in result.output
    assert len(result.output.strip().splitlines()) == 1 and not (tmp_path / "x.bmp").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.JPEG", "x.jpg", "x.pdf", "x.png"]   # no temporaries


def test_help_names_the_verify_cases_and_the_shipped_scenes():
    verify = CliRunner().invoke(main, ["verify", "--help"]).output
    for name in ("static_1d", "mode_2", "homologous_1d", "breathing_2d", "sod"):
        assert name in verify
    run = " ".join(CliRunner().invoke(main, ["run", "--help"]).output.split())
    assert "name of a scene shipped with sphsim" in run


def test_blow_up_by_particles_flying_apart_gets_the_courant_hint(tmp_path):
    """dt 25x the Courant step without damping: the cloud flies apart (the cell list refuses to
    bin it) and the message says which dt to use, as for a NaN."""
    result = CliRunner().invoke(main, ["run", "collapse", "--set", "effects=[pressure, toy_gravity]",
                                       "--set", "time.dt=3", "--set", "time.t_end=200", "--set",
                                       "output.every=100", "--set", "checks.max_extent=0",   # no bound: the cell list sees it
                                       "-o", str(tmp_path / "out"), "--no-plot"])
    assert result.exit_code == 1
    last = result.output.strip().splitlines()[-1]
    assert "too far apart to bin" in last and "Courant number" in last and "set time.dt <=" in last
