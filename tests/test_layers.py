"""The house: the layers declared in pyproject.toml hold (lint-imports), no module imports itself
round a circle, and the top-level listing is the architecture. Each check is also run on a copy
of the package with one bad import added, to show that it catches one."""
import shutil
import subprocess
import sys
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "sphsim"
LINT = Path(sys.executable).parent / "lint-imports"
SUBPACKAGES = ("analysis", "engine", "io", "scene", "run", "viz", "verify", "sweep", "cli")


def lint(root):
    """lint-imports over the sphsim found in `root` (with root's pyproject.toml): (code, output)."""
    env = {"PATH": str(LINT.parent), "PYTHONPATH": str(root), "HOME": str(root)}
    done = subprocess.run([str(LINT), "--no-cache"], cwd=root, env=env, capture_output=True, text=True)
    return done.returncode, done.stdout + done.stderr


def circles(graph):
    """Every set of modules that import each other round a circle (strongly connected, > 1)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):   # Tarjan's algorithm, iterative over each module's imports
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.find_modules_directly_imported_by(v):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return found


def copy_with(tmp_path, module, line):
    """A copy of the package and pyproject.toml in tmp_path, `line` appended to `module` (a path
    inside sphsim/)."""
    shutil.copytree(PACKAGE, tmp_path / "sphsim", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    target = tmp_path / "sphsim" / module
    target.write_text(target.read_text() + f"\n{line}\n")
    return tmp_path


def test_the_layer_contracts_are_kept():
    code, output = lint(ROOT)
    assert code == 0, output
    assert "0 broken" in output and "5 kept" in output, output


def test_an_upward_import_breaks_the_layers(tmp_path):
    """The engine importing the run loop (as the compile service once did through its warm-up)."""
    code, output = lint(copy_with(tmp_path, "engine/particles.py", "import sphsim.run.simulation"))
    assert code == 1 and "Layers: the CLI on top" in output and "BROKEN" in output, output


def test_kernels_importing_physics_breaks_the_seams(tmp_path):
    code, output = lint(copy_with(tmp_path, "engine/kernels/cubic.py", "import sphsim.engine.physics.pressure"))
    assert code == 1 and "know nothing of physics" in output, output


def test_gravity_importing_a_physics_term_breaks_its_contract(tmp_path):
    code, output = lint(copy_with(tmp_path, "engine/gravity/walk.py", "import sphsim.engine.physics.self_gravity"))
    assert code == 1 and "Self-gravity reads the kernels" in output and "BROKEN" in output, output


def test_no_import_circles():
    assert circles(grimp.build_graph("sphsim")) == []


def test_a_circle_inside_one_layer_is_found(tmp_path):
    """The layers contract allows imports within a layer; the circle check is what catches the
    scene registry and the config importing each other (a circle the code once had)."""
    root = copy_with(tmp_path, "scene/registry.py", "import sphsim.scene.config")
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import grimp, sphsim; "
            f"from test_layers import circles; print(sphsim.__file__); print(circles(grimp.build_graph('sphsim', cache_dir=None)))")
    done = subprocess.run([sys.executable, "-c", code], env={"PYTHONPATH": str(root)}, cwd=root, capture_output=True,
                          text=True)
    where, found = done.stdout.splitlines()
    assert where == str(root / "sphsim" / "__init__.py"), done.stderr
    assert "['sphsim.scene.config', 'sphsim.scene.registry']" in found, found


def test_the_top_level_listing_is_the_architecture():
    """At most 14 entries: the layers, the shipped configs and sweeps, __init__, errors, __main__;
    each layer says in its docstring what it holds and what it may import."""
    entries = sorted(p.name for p in PACKAGE.iterdir() if p.name != "__pycache__")
    assert len(entries) <= 14, entries
    assert set(entries) == {*SUBPACKAGES, "configs", "sweeps", "__init__.py", "errors.py", "__main__.py"}
    for name in SUBPACKAGES:
        init = PACKAGE / name / "__init__.py"
        doc = compile(init.read_text(), str(init), "exec").co_consts[0]
        assert isinstance(doc, str) and "import" in doc.lower(), f"{name}/__init__.py says nothing of its imports"


@pytest.mark.parametrize("command", [["-m", "sphsim", "--help"], ["-m", "sphsim.cli", "--help"]])
def test_python_dash_m_runs_the_command(command):
    done = subprocess.run([sys.executable, *command], capture_output=True, text=True)
    assert done.returncode == 0 and "Usage:" in done.stdout and "collide" in done.stdout, done.stderr
