"""The scene schema: every config key declared once, with its default, how it is coerced and
what it must satisfy (sphsim.scene.config reads YAML and --set into these frozen dataclasses).

PyYAML reads `1e-3` as a string and `no` as False, so values are coerced by the declared type.
"""
import os
from dataclasses import dataclass, field

from sphsim.scene.bounds import parse_number, path_problem

AUTO = "auto"
UNSET = "none"   # kernel.neighbours not given: kernel.h decides


# -- coercion: value -> declared type, or a message -------------------------------------------

def as_float(value):
    return parse_number(value)


def as_int(value):
    return parse_number(value, integer=True)


def as_str(value):
    if not isinstance(value, str):
        raise TypeError
    return value


def _path(value, kind):
    """A path: checked (length, NUL, what it is if it exists) by the one path check before
    anything stats it; '' is none."""
    problem = path_problem(value, kind) if value != "" else None
    if problem:
        raise ValueError(problem)
    return os.fspath(value)


def as_folder(value):
    return _path(value, "folder")


def as_file(value):
    return _path(value, "file")


def as_float_or_auto(value):
    return AUTO if value == AUTO else as_float(value)


def as_neighbours(value):
    return value if value in (AUTO, UNSET) else as_float(value)


def as_floats(value):
    """A list of numbers (one per axis); a single number stands for a list of one."""
    if isinstance(value, (int, float, str)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, (list, tuple)) or len(value) > 3:
        raise TypeError
    return tuple(as_float(v) for v in value)


def as_axes(value):
    """'auto' (the scene's own choice) or a list of axis names ([] for none)."""
    return AUTO if value == AUTO else as_names(value)


def as_names(value):
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise TypeError
    return tuple(value)


_TYPE_NAMES = {as_float: "a number", as_int: "an integer", as_str: "a string", as_folder: "a path", as_file: "a path",
               as_float_or_auto: "a number or 'auto'",
               as_neighbours: "a number, 'auto' or 'none'", as_names: "a list of names",
               as_floats: "a list of up to 3 numbers", as_axes: "a list of axes (x, y, z) or 'auto'"}


def positive(x):
    return None if x == AUTO or x > 0 else "must be > 0"


def non_negative(x):
    return None if x >= 0 else "must be >= 0"


def at_least_one(x):
    return None if x >= 1 else "must be >= 1"


def one_of(*choices):
    return lambda x: None if x in choices else f"must be one of {', '.join(map(str, choices))}"


def option(default, coerce, check=None, key=None):
    """A config key: default, coercion, validity check, and its YAML name when not the field's."""
    return field(default=default, metadata=dict(coerce=coerce, check=check, key=key))


# -- the schema --------------------------------------------------------------------------------

@dataclass(frozen=True)
class ParticlesConfig:
    n: int = option(100, as_int, at_least_one)
    seed: int = option(0, as_int, non_negative)
    per_side: int = option(32, as_int, at_least_one)   # the lattice scenes' resolution (sphsim.scene.lattice)


@dataclass(frozen=True)
class StarConfig:
    mass: float = option(2.0, as_float, positive)
    radius: float = option(0.75, as_float, positive)


@dataclass(frozen=True)
class StarSpec:
    """One star of a collision: particle count, mass, radius, seed, optional relaxed snapshot."""
    n: int = option(100, as_int, at_least_one)
    mass: float = option(1.0, as_float, positive)
    radius: float = option(0.5, as_float, positive)
    seed: int = option(0, as_int, non_negative)
    relaxed: str = option("", as_file)


@dataclass(frozen=True)
class CollisionConfig:
    separation: float = option(1.5, as_float, positive)
    speed: float = option(0.5, as_float, non_negative)
    impact_parameter: float = option(0.0, as_float)
    relax_time: float = option(10.0, as_float, positive)
    relax_nu: float = option(1.0, as_float, positive)


@dataclass(frozen=True)
class InitialConfig:
    """Where a toy star starts: a relaxed snapshot, or the random cloud relaxed for relax_time."""
    from_: str = option("", as_file, key="from")
    relax_time: float = option(0.0, as_float, non_negative)
    relax_nu: float = option(1.0, as_float, positive)


@dataclass(frozen=True)
class PerturbationConfig:
    kind: str = option("none", as_str, one_of("none", "mode", "homologous"))
    mode: int = option(1, as_int, lambda m: None if 0 <= m <= 50 else "must be between 0 and 50")
    amplitude: float = option(0.0, as_float)


@dataclass(frozen=True)
class ShockTubeConfig:
    """Sod (1978): left and right states meeting at x = 0 (physics.md section 5)."""
    rho_left: float = option(1.0, as_float, positive)
    p_left: float = option(1.0, as_float, positive)
    rho_right: float = option(0.125, as_float, positive)
    p_right: float = option(0.1, as_float, positive)
    n_left: int = option(400, as_int, at_least_one)
    half_width: float = option(1.0, as_float, positive)
    h_factor: float = option(1.2, as_float, positive)


@dataclass(frozen=True)
class SedovConfig:
    """The Sedov-Taylor blast (sphsim.scene.sedov)."""
    energy: float = option(1.0, as_float, positive)
    pressure_ratio: float = option(1e-5, as_float, lambda r: None if 0 < r < 1 else "must be in (0, 1)")


@dataclass(frozen=True)
class NohConfig:
    """The Noh implosion (sphsim.scene.noh): the cold gas's pressure (the exact solution's is 0)."""
    pressure: float = option(1e-6, as_float, positive)


@dataclass(frozen=True)
class EosConfig:
    kind: str = option("polytropic", as_str)
    k: float = option(0.1, as_float, positive)
    n: float = option(1.0, as_float, positive)
    gamma: object = option(AUTO, as_float_or_auto, lambda g: None if g == AUTO or g > 1 else "must be > 1")


@dataclass(frozen=True)
class ViscosityConfig:
    alpha: float = option(1.0, as_float, non_negative)
    beta: float = option(2.0, as_float, non_negative)


@dataclass(frozen=True)
class ViscositySwitchConfig:
    """Per-particle alpha (Cullen & Dehnen 2010; sphsim.engine.physics.viscosity_switch)."""
    kind: str = option("cullen_dehnen", as_str, one_of("cullen_dehnen", "balsara"))
    alpha_max: float = option(1.0, as_float, non_negative)
    alpha_min: float = option(0.0, as_float, non_negative)
    beta_factor: float = option(2.0, as_float, non_negative)   # beta_ij = beta_factor alpha_ij
    decay: float = option(0.1, as_float, positive)   # tau = h / (decay c)
    # reconstructed: v_ij at the pair's midpoint from each side's gradient (needs kernel.gradient: iad)
    velocity: str = option("pairwise", as_str, one_of("pairwise", "reconstructed"))


@dataclass(frozen=True)
class ConductivityConfig:
    """Artificial thermal conductivity (Price 2008; sphsim.engine.physics.conductivity)."""
    alpha_u: float = option(1.0, as_float, non_negative)


@dataclass(frozen=True)
class GravityConfig:
    """Self-gravity (the self_gravity effect; sphsim.engine.gravity): Newton's G, the tree's
    opening angle (a node of opening radius b_max acts as its multipoles where b_max < theta d),
    the method (a tree walk, or the O(N^2) direct sum) and the multipoles a node carries."""
    G: float = option(1.0, as_float, positive)
    opening_angle: float = option(0.5, as_float, lambda t: None if 0 < t <= 1.5 else "must be in (0, 1.5]")
    method: str = option("tree", as_str, one_of("tree", "direct"))
    multipole: str = option("quadrupole", as_str, one_of("quadrupole", "monopole"))   # what an accepted node carries


@dataclass(frozen=True)
class EnergyConfig:
    """What the energy effect evolves: u by du/dt, or e = v^2/2 + u by de/dt (u = e - v^2/2)."""
    form: str = option("internal", as_str, one_of("internal", "total"))


@dataclass(frozen=True)
class ToyGravityConfig:
    lam: object = option(AUTO, as_float_or_auto, positive, key="lambda")


@dataclass(frozen=True)
class DampingConfig:
    nu: float = option(1.0, as_float, non_negative)


@dataclass(frozen=True)
class KernelConfig:
    kind: str = option("truncated_gaussian", as_str)
    h: object = option(AUTO, as_float_or_auto, positive)
    h_factor: float = option(1.0, as_float, positive)   # scales the scene's auto rule (a sweep knob)
    # Target mean neighbours inside the support (sphsim/scene/resolution.py); over h and h_factor.
    neighbours: object = option(UNSET, as_neighbours, lambda x: None if x in (AUTO, UNSET) or x >= 2
                                else "must be at least 2, 'auto' or 'none'")
    # How the momentum and energy equations take the kernel's gradient (sphsim.engine.scheme)
    gradient: str = option("standard", as_str, one_of("standard", "iad"))


@dataclass(frozen=True)
class VariableHConfig:
    """h_i = eta (m_i/rho_i)^(1/d), solved with the density (read when effects names variable_h)."""
    eta: object = option(AUTO, as_float_or_auto, positive)
    tolerance: float = option(1e-6, as_float, lambda t: None if 0 < t < 0.1 else "must be in (0, 0.1)")
    max_iterations: int = option(50, as_int, lambda n: None if 1 <= n <= 10000 else "must be 1 to 10000")
    h_max: object = option(AUTO, as_float_or_auto, positive)
    h_min: object = option(AUTO, as_float_or_auto, positive)


@dataclass(frozen=True)
class TimeConfig:
    t_end: float = option(20.0, as_float, positive)
    dt: object = option(0.04, as_float_or_auto, positive)
    cfl: float = option(0.3, as_float, positive)
    force_factor: float = option(0.25, as_float, positive)


@dataclass(frozen=True)
class OutputConfig:
    dir: str = option("output/collapse", as_folder, lambda d: "must not be empty" if not d else None)
    every: float = option(1.0, as_float, positive)


@dataclass(frozen=True)
class BoxConfig:
    """The box a scene lives in (sphsim.scene.resolution.box_of): bounds per axis, and the axes
    that wrap (positions folded in, separations by minimum image). Empty: the scene's own box
    (a periodic scene's), else none; periodic: auto takes the scene's own axes."""
    lo: tuple = option((), as_floats)
    hi: tuple = option((), as_floats)
    periodic: object = option(AUTO, as_axes, lambda axes: None if axes == AUTO or set(axes) <= {"x", "y", "z"}
                              else "must name axes among x, y, z, or be 'auto'")


@dataclass(frozen=True)
class ChecksConfig:
    """Physical-validity checks during a run (sphsim.run.validity)."""
    max_extent: float = option(1000.0, as_float, non_negative)     # 0: no bound
    energy_drift: float = option(0.1, as_float, non_negative)      # 0: no warning


@dataclass(frozen=True)
class Scene:
    scene: str = option("toy_star", as_str)
    dim: int = option(2, as_int, one_of(1, 2, 3))
    effects: tuple = option(("pressure", "toy_gravity", "damping"), as_names)
    particles: ParticlesConfig = ParticlesConfig()
    star: StarConfig = StarConfig()
    eos: EosConfig = EosConfig()
    toy_gravity: ToyGravityConfig = ToyGravityConfig()
    damping: DampingConfig = DampingConfig()
    viscosity: ViscosityConfig = ViscosityConfig()
    viscosity_switch: ViscositySwitchConfig = ViscositySwitchConfig()
    conductivity: ConductivityConfig = ConductivityConfig()
    gravity: GravityConfig = GravityConfig()
    energy: EnergyConfig = EnergyConfig()
    kernel: KernelConfig = KernelConfig()
    variable_h: VariableHConfig = VariableHConfig()
    time: TimeConfig = TimeConfig()
    output: OutputConfig = OutputConfig()
    initial: InitialConfig = InitialConfig()
    perturbation: PerturbationConfig = PerturbationConfig()
    shock_tube: ShockTubeConfig = ShockTubeConfig()
    sedov: SedovConfig = SedovConfig()
    noh: NohConfig = NohConfig()
    star1: StarSpec = StarSpec(n=400, mass=4.0, radius=0.75, seed=1)
    star2: StarSpec = StarSpec(n=100, mass=1.0, radius=0.5, seed=2)
    collision: CollisionConfig = CollisionConfig()
    checks: ChecksConfig = ChecksConfig()
    box: BoxConfig = BoxConfig()
