"""Effects: one module per physical term, looked up by the name a scene gives in `effects`.

An effect module defines::

  STAGE          "pair" (summed over neighbours) or "particle" (once per particle); "smoothing"
                 for an effect that changes how h is found instead of adding a term (listed in
                 SMOOTHING_EFFECTS; it names its scheme, SCHEME, a module of sphsim/engine/smoothing/)
  NEEDS_EOS      True when its term reads pressure or sound speed
  <Name>Params   a NamedTuple of its parameters, defined in the module (so numba caches it) and
                 named uniquely: numba's parallel lowering confuses same-named NamedTuple classes
  params(scene, derived) -> Params
  term           jitted; pair: term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm), particle: term(i, S, prm).
                 It returns (ax, ay, az, du, vsig): contributions to dv_i/dt and du_i/dt, and the
                 signal speed the term implies (read only when SIGNAL_SPEED is set). Terms are pure: the loop driver does all writing.
                 grad_i W(r_ij, h_i) = Fi (dx, dy, dz) and grad_i W(r_ij, h_j) = Fj (dx, dy, dz),
                 dx = x_i - x_j, w = W(r_ij, h_i), h the pair's mean smoothing length; with fixed
                 h, Fi = Fj. P_rho2 holds P_i / (Omega_i rho_i^2) (Omega = 1 with fixed h).
  term_corrected optional, the pair term under kernel.gradient: iad (sphsim.engine.scheme):
                 term_corrected(i, j, dx, dy, dz, w, Fi, Fj, gi, gj, h, S, prm), gi and gj the
                 corrected gradients (3-tuples) that stand for grad_i W(r_ij, h_i) and
                 grad_i W(r_ij, h_j); P_rho2 then holds P_i / rho_i^2. A term without one keeps
                 its term there.
  term_name(scene) optional: under kernel.gradient: iad, the name of another pair function of
                 the module that the scene's config picks (or None): chosen when the loops are
                 generated, not by a branch in them
  SIGNAL_SPEED   optional, True when the term's 5th value can exceed the sound speed and must
                 be tracked per pair (viscosity); otherwise the sound speed c_i stands for it
  EVOLVES_U      optional, True when the integrator must evolve u with du/dt (energy equation)
  prepare(S, prm) -> prm    optional: refreshes parameters before each force evaluation.
  potential_energy(S, prm)  optional: its share of the diagnostics' potential energy.
  max_dt(prm, factor)       optional: the largest step its own timescale allows under time.dt: auto
                            (factor = time.force_factor), e.g. 1/sqrt(lambda) for toy gravity;
  MAX_DT_RULE               with max_dt: how it reads ("time.force_factor / nu"), for warnings.
  GRADIENTS                 optional, True when the term reads div v and curl v: the scheme then
                            emits velocity_gradients, and before each force pass the loop calls
                            update(S, prm, divv, curl, dt, order) -> prm (order: the re-ordering
                            of the state since the last pass, or None); carried(prm) -> {name:
                            array} and restore(prm, carried) -> prm keep its state across resumes.
  FIELD                     optional, True when its prm is filled before each force pass by the
                            gravity seam (sphsim.engine.gravity): fill(prm, field, S) -> prm.
  USES                      optional: the modules its jitted code calls into (their source goes
                            into the generated module's fingerprint, so an edit recompiles)
  resolve(scene, derived)   optional: {key: value} of its config section with 'auto' resolved,
                            stored in the snapshots' /Parameters as NAME.key.

An EOS module may define start(S, scene) -> bool: fill in the initial state it needs (the ideal
gas: u on the polytrope) and say whether it changed anything.
An effect a scene does not name is never imported into the generated loops, so it is neither
compiled nor run (see sphsim/engine/scheme.py).

May import: `sphsim.engine.jit` and `sphsim.analysis` (exact values a term's parameters need);
not the kernels or the neighbour search (an import-linter contract in pyproject.toml). The
'auto' values of a section come resolved in `derived` from the scene layer.
"""
import importlib

EFFECTS = {
    "pressure": "sphsim.engine.physics.pressure",
    "pressure_1977": "sphsim.engine.physics.pressure_1977",
    "toy_gravity": "sphsim.engine.physics.toy_gravity",
    "damping": "sphsim.engine.physics.damping",
    "mutual_gravity": "sphsim.engine.physics.mutual_gravity",
    "viscosity": "sphsim.engine.physics.viscosity",
    "viscosity_switch": "sphsim.engine.physics.viscosity_switch",
    "conductivity": "sphsim.engine.physics.conductivity",
    "self_gravity": "sphsim.engine.physics.self_gravity",
    "self_gravity_softening": "sphsim.engine.physics.self_gravity_softening",
    "energy": "sphsim.engine.physics.energy",
    "variable_h": "sphsim.engine.physics.variable_h",
}

# Terms no scene names: the scheme adds each where a scene names all the effects it lists.
DERIVED_EFFECTS = {"self_gravity_softening": ("self_gravity", "variable_h")}


def derived_effects(effect_names):
    """The derived terms a scene with these effects gets."""
    return [name for name, needs in DERIVED_EFFECTS.items() if set(needs) <= set(effect_names)]


# The config section an effect reads where it is not named after the effect (the and
# the field's `gravity.G` for self_gravity): `sphsim info` hides it with its effect.
SECTION_OF = {"self_gravity": "gravity"}


def section_of(effect_name):
    """The config section of effect `effect_name`."""
    return SECTION_OF.get(effect_name, effect_name)


# Effects that are a smoothing-length scheme rather than a term (STAGE "smoothing"): listed here
# so that a fixed-h scene never imports them to ask.
SMOOTHING_EFFECTS = ("variable_h",)

EOS = {
    "polytropic": "sphsim.engine.physics.polytropic",
    "ideal_gas": "sphsim.engine.physics.ideal_gas",
}


def effect_module(name):
    """The module of effect `name` (a key of EFFECTS)."""
    return importlib.import_module(EFFECTS[name])


def eos_module(name):
    """The module of equation of state `name` (a key of EOS)."""
    return importlib.import_module(EOS[name])


def smoothing_sections(scene, derived):
    """(effects, sections) that carry the scene's smoothing scheme, 'auto' resolved, into a scene
    derived from this one (a relaxation); ([], {}) with fixed h, without importing anything."""
    names = [name for name in scene.effects if name in SMOOTHING_EFFECTS]
    if not names:
        return [], {}
    return effect_module(names[0]).sections(scene, derived)


def resolved_sections(scene, derived):
    """{NAME.key: value} of what the scene's effects resolve (their `resolve` hooks)."""
    out = {}
    for name in scene.effects:
        module = effect_module(name)
        if hasattr(module, "resolve"):
            out.update({f"{name}.{key}": value for key, value in module.resolve(scene, derived).items()})
    return out
