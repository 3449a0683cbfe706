"""Scene configuration: YAML file -> dict -> --set overrides -> frozen dataclasses.

Every key is declared once, in sphsim.scene.schema, with its default, how it is coerced and what it
must satisfy. Errors are ConfigError with the dotted path of the key, and a "did you mean" for
misspellings.
"""
import difflib
from dataclasses import fields, is_dataclass
from pathlib import Path

import yaml

from sphsim.scene.bounds import (MAX_FILE_BYTES, MAX_SNAPSHOTS, MAX_STEPS, VALUE_CHARS, InputRefused,
                                 InputTooLarge, checked_path, cut, cut_path, load_yaml, short)
from sphsim.errors import ConfigError  # noqa: F401 (re-exported: the name callers know)
from sphsim.scene.schema import _TYPE_NAMES, AUTO, UNSET, Scene  # noqa: F401 (AUTO, UNSET re-exported)




def _key(f):
    return f.metadata.get("key") or f.name


def dotted_keys(cls=Scene, prefix=""):
    """Every valid dotted key of the schema."""
    keys = []
    for f in fields(cls):
        path = prefix + _key(f)
        keys += dotted_keys(f.type, path + ".") if is_dataclass(f.type) else [path]
    return keys


def suggest(word, candidates):
    """The candidate `word` was most likely meant to be (close spelling or a prefix), or None."""
    close = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    if close:
        return close[0]
    prefixed = [c for c in candidates if c.startswith(word) or word.startswith(c)]
    return prefixed[0] if prefixed else None


def _unknown(prefix, name, section_keys):
    path = prefix + name
    guess = suggest(path, [prefix + k for k in section_keys]) or suggest(path, dotted_keys())
    hint = f"; did you mean '{guess}'?" if guess else f"; valid here: {', '.join(section_keys)}"
    return ConfigError(f"{cut(path)}: unknown key{hint}")


def _build(cls, data, prefix, default=None):
    """An instance of cls from `data`, keys it omits taken from `default` (or the field defaults)."""
    if not isinstance(data, dict):
        raise ConfigError(f"{prefix.rstrip('.') or 'scene'}: expected a mapping of keys")
    known = {_key(f): f for f in fields(cls)}
    for name in data:
        if name not in known:
            raise _unknown(prefix, str(name)[:VALUE_CHARS + 1], list(known))   # a huge key: cut
    values = {}
    for name, f in known.items():
        path = prefix + name
        if is_dataclass(f.type):
            values[f.name] = _build(f.type, data.get(name, {}), path + ".", f.default)
        elif name in data:
            values[f.name] = _coerce(path, data[name], f.metadata)
        elif default is not None:
            values[f.name] = getattr(default, f.name)
    return cls(**values)


def _coerce(path, raw, meta):
    coerce, check = meta["coerce"], meta["check"]
    try:
        value = coerce(raw)
    except (TypeError, ValueError) as err:
        detail = str(err) if isinstance(err, ValueError) and str(err) and "could not" not in str(err) \
            else f"expected {_TYPE_NAMES[coerce]}, got {short(raw)}"
        raise ConfigError(f"{path}: {detail}") from None
    problem = check(value) if check else None
    if problem:
        raise ConfigError(f"{path}: {problem} (got {short(raw)})")
    return value


def parse_override(text):
    """'a.b=value' -> (['a', 'b'], value parsed as YAML, no aliases); a (key, value) pair is
    taken literally (paths from the command line: '#', ':' or '@' in them are not YAML)."""
    if isinstance(text, tuple) and len(text) == 2:
        return str(text[0]).split("."), text[1]
    if not isinstance(text, str):
        raise ConfigError(f"--set {short(text)}: expected KEY=VALUE text, e.g. particles.n=2000")
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {short(text)}: expected KEY=VALUE, e.g. particles.n=2000")
    key = key.strip()
    try:
        value = load_yaml(raw, aliases=False) if raw.strip() else ""
    except InputRefused as err:
        raise ConfigError(f"{cut(key)}: value {short(raw)} refused: {err}") from None
    except yaml.YAMLError:
        raise ConfigError(f"{cut(key)}: cannot parse value {short(raw)}") from None
    return key.split("."), value


def apply_overrides(data, overrides):
    """Apply --set overrides (dotted paths) to the raw scene dict, in order."""
    for text in overrides:
        path, value = parse_override(text)
        node = data
        for depth, part in enumerate(path[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"{cut('.'.join(path[:depth + 1]))}: is a value, not a section")
            node = child
        node[path[-1]] = value
    return data


def find_file(name, folder, what, listing, base=Path(".")):
    """NAME as a path (as given, or relative to `base`), or else the file of that name shipped in
    sphsim/FOLDER (`collapse`, `sod.yaml`, ...); a ConfigError listing what ships otherwise."""
    from importlib import resources

    checked_path(name, cut(name), "file")   # refused: the value cut as values are
    for candidate in (Path(name), Path(base) / name):
        if candidate.is_file():
            return candidate
    shipped_dir = Path(str(resources.files("sphsim") / folder))
    shipped = shipped_dir / (Path(name).name if Path(name).suffix else f"{Path(name).name}.yaml")
    if Path(name).parent == Path(".") and shipped.is_file():
        return shipped
    known = ", ".join(sorted(p.stem for p in shipped_dir.glob("*.yaml")))
    raise ConfigError(f"{cut_path(name)}: no such {what} ({listing} shipped with sphsim: {known})")


def read_yaml(path):
    """The raw scene dict of a YAML file (bounded: sphsim.scene.bounds); an empty file is refused."""
    path = Path(checked_path(path, cut(path), "file"))
    if not path.is_file():
        raise ConfigError(f"{cut_path(path)}: no such config file")
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise InputTooLarge(f"larger than {MAX_FILE_BYTES >> 20} MiB")
        data = load_yaml(path.read_text())
    except InputRefused as err:
        raise ConfigError(f"{cut_path(path)}: refused: {err}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        raise ConfigError(f"{cut_path(path)}: not valid YAML{where}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{cut_path(path)}: cannot read ({err.__class__.__name__})") from None
    if data is None:   # an empty file (or only comments) would run on built-in defaults unseen
        raise ConfigError(f"{cut_path(path)}: empty file (no keys); write at least 'scene: toy_star'")
    return data


def scene_from_dict(data):
    """Validated Scene from a raw dict; the registries decide which names exist."""
    scene = _build(Scene, data, "")
    _check_names(scene)
    _check_sections(scene, data)
    _check_consistency(scene)
    return scene


def foreign_sections(scene):
    """The sections of other scenes, which this scene ignores."""
    from sphsim.scene import registry as scenes

    return tuple(set(scenes.ALL_SECTIONS) - set(scenes.scene_module(scene.scene).SECTIONS))


def _check_sections(scene, data):
    """A section that belongs to another scene would be silently ignored: refuse it."""
    from sphsim.scene import registry as scenes

    foreign = foreign_sections(scene)
    for name in data:
        if name in foreign:
            used = ", ".join(scenes.scene_module(scene.scene).SECTIONS)
            raise ConfigError(f"{name}: not used by scene '{scene.scene}' (it uses {used})")


def _check_consistency(scene):
    _check_steps(scene.time)
    count = scene.time.t_end / scene.output.every
    if count > MAX_SNAPSHOTS:   # refused up front: e.g. every = 1e-300 wrote a file every step
        raise ConfigError(f"output.every: {scene.output.every:g} writes {count:.3g} snapshots up to "
                          f"time.t_end = {scene.time.t_end:g}; at most {MAX_SNAPSHOTS} (raise output.every)")
    vh = scene.variable_h
    _check_neighbours(scene)
    if AUTO not in (vh.h_min, vh.h_max) and vh.h_min >= vh.h_max:
        raise ConfigError(f"variable_h.h_min: must be below variable_h.h_max = {vh.h_max:g} (got {vh.h_min:g})")
    if "self_gravity" in scene.effects:
        _check_self_gravity(scene)
    if "energy" in scene.effects and scene.eos.kind != "ideal_gas":
        raise ConfigError("effects: 'energy' evolves u, which only eos.kind: ideal_gas reads "
                          f"(got eos.kind: {scene.eos.kind})")


def _check_self_gravity(scene):
    """Self-gravity is the 3D Newtonian field (the 1D/2D potential, growing linearly or as a log,
    is another physics); of an open box (sphsim.scene.box refuses a periodic one)."""
    if scene.dim != 3:
        raise ConfigError(f"effects: self_gravity is 3D only (got dim: {scene.dim}); "
                          "in 1D and 2D use toy_gravity or mutual_gravity")


def _check_steps(time):
    """A fixed dt that would take more than MAX_STEPS steps is refused before the run (the
    adaptive step's floor, t_end / MAX_STEPS, is held during it: sphsim.run.simulation)."""
    steps = time.t_end / time.dt if time.dt != AUTO else 0
    if steps > MAX_STEPS:
        count = f"{steps:.3g}" if steps < float("inf") else "more than 1e308"
        raise ConfigError(f"time.dt: {time.dt:.3g} takes {count} steps to time.t_end = "
                          f"{time.t_end:g}; at most {MAX_STEPS:.0e} (raise time.dt, or time.dt: auto)")


def _check_neighbours(scene):
    from sphsim.scene import registry as scenes

    count, eta = scene.kernel.neighbours, scene.variable_h.eta
    if count == UNSET:
        return
    if "variable_h" in scene.effects and eta != AUTO:
        raise ConfigError(f"kernel.neighbours: sets variable_h.eta, which is also given ({eta:g}); give one of them")
    n = scenes.scene_module(scene.scene).particle_count(scene)
    if count != AUTO and count >= n:
        raise ConfigError(f"kernel.neighbours: must be below the particle count {n} (got {count:g})")


def load_scene(path, overrides=()):
    """Scene from a YAML file with --set overrides applied."""
    if isinstance(overrides, (str, bytes)) or not isinstance(overrides, (list, tuple)):
        raise ConfigError(f"overrides: expected a list of KEY=VALUE texts or a dict, got {short(overrides)}")
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{cut_path(path)}: expected a mapping of keys at the top level")
    return scene_with_overrides(data, overrides)


def scene_with_overrides(data, overrides=()):
    """Scene from a raw scene dict with --set overrides applied; `data` itself is left as it was
    (a sweep builds every point from one base)."""
    import copy

    return scene_from_dict(apply_overrides(copy.deepcopy(data), overrides))


def _check_names(scene):
    from sphsim.engine import kernels, physics
    from sphsim.scene import registry as scenes

    _check_name("scene", scene.scene, scenes.SCENES)
    _check_name("kernel.kind", scene.kernel.kind, kernels.KERNELS)
    _check_name("eos.kind", scene.eos.kind, physics.EOS)
    for name in scene.effects:
        _check_name("effects", name, physics.EFFECTS)
        if name in physics.DERIVED_EFFECTS:
            raise ConfigError(f"effects: {name} is not named: it comes with "
                              f"{' and '.join(physics.DERIVED_EFFECTS[name])}")
    if len(set(scene.effects)) != len(scene.effects):
        raise ConfigError(f"effects: listed twice: {list(scene.effects)}")


def _check_name(path, name, registry):
    if name not in registry:
        guess = suggest(name, list(registry))
        hint = f"; did you mean '{guess}'?" if guess else ""
        raise ConfigError(f"{path}: unknown name {short(name)}{hint} (known: {', '.join(registry)})")


def flatten(obj, prefix="", skip=()):
    """{dotted key: value} of a Scene (tuples become lists), leaving out the sections in skip."""
    out = {}
    for f in fields(obj):
        value, path = getattr(obj, f.name), prefix + _key(f)
        if path in skip:
            continue
        if is_dataclass(value):
            out.update(flatten(value, path + "."))
        else:
            out[path] = list(value) if isinstance(value, tuple) else value
    return out
