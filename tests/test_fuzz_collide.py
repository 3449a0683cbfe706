"""Property-based: any `sphsim collide` input (star, collision, eos and kernel keys, the option
shortcuts) either runs or is refused in one line, like tests/test_fuzz_input.py over `run`.

Every example relaxes both stars and runs the impact, so the sizes stay tiny and the time is
forced short after whatever the example sets: CHEAP comes last. The valid kernel and EOS names
drawn are few on purpose: each new combination compiles three schemes (two relaxations and
the impact), and CI starts with cold caches.
"""
import os
import tempfile
from pathlib import Path

from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from sphsim.cli import main
from test_fuzz_input import FUZZ, SCALARS, assert_ran_or_refused, dump

STAR_KEYS = [f"star{s}.{k}" for s in (1, 2) for k in ("n", "mass", "radius", "seed", "relaxed", "bogus")]
KEYS = STAR_KEYS + [f"collision.{k}" for k in ("separation", "speed", "impact_parameter", "relax_nu", "x")] \
    + ["eos.kind", "eos.k", "eos.n", "kernel.kind", "kernel.h", "kernel.h_factor", "star3.n", "star1"]
PLAUSIBLE = st.sampled_from(["0", "1", "2", "3", "10", "25", "-1", "0.5", "0.1", "1.5", "2.5", "1e-3", "auto",
                             "cubic_spline", "polytropic", "ideal_gas", "lucy", "nan", "[1, 2]", "{n: 3}",
                             "/no/such/relaxed.h5", "''"])
ANY = st.one_of(SCALARS, st.lists(SCALARS, max_size=2)).map(dump)
OVERRIDES = st.lists(st.tuples(st.sampled_from(KEYS), st.one_of(PLAUSIBLE, PLAUSIBLE, ANY)), max_size=3)
NUMBERS = st.one_of(st.integers(-3, 30), st.floats(allow_nan=True, allow_infinity=True, width=32))
SHORTCUTS = st.lists(st.tuples(st.sampled_from(["--n1", "--n2", "--m1", "--m2", "--r1", "--r2", "--separation",
                                                "--speed", "--impact-parameter"]), NUMBERS), max_size=2)
SMALL = ["--n1", "24", "--n2", "12"]   # first, so an example's own --n1/--n2 or --set wins
CHEAP = ["collision.relax_time=0.05", "time.t_end=0.05", "output.every=0.05", "time.dt=0.01"]   # last


def _value(option, number):
    """Click types --n1/--n2 as int and the rest as float: give each a value of its type."""
    return str(int(number) if number == number and abs(number) < 1e9 else 5) if option in ("--n1", "--n2") \
        else repr(float(number))


# Fewer examples than the run fuzz: each one relaxes two stars (SPHSIM_FUZZ_EXAMPLES for more).
@settings(FUZZ, max_examples=int(os.environ.get("SPHSIM_FUZZ_EXAMPLES", "30")))
@given(OVERRIDES, SHORTCUTS)
def test_collide_inputs_run_or_are_refused(tmp_path, pairs, shortcuts):
    args = list(SMALL)
    for option, number in shortcuts:
        args += [option, _value(option, number)]
    for text in [f"{k}={v}" for k, v in pairs] + CHEAP:
        args += ["--set", text]
    out = Path(tempfile.mkdtemp(dir=tmp_path)) / "out"   # tmp_path is shared by all examples
    result = CliRunner().invoke(main, ["collide", *args, "-o", str(out), "--no-plot", "--no-movie",
                                       "--overwrite"])
    assert_ran_or_refused(result)
    if result.exit_code == 0:
        assert sorted(out.glob("snapshot_*.h5")) and (out / "relaxed_star1.h5").is_file()
