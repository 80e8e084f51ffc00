"""Parameter files of ``python -m solver run PARAMS.yaml``: keys, defaults and validation.

Every key has a default (the setup's standard value) except ``setup``. Unknown keys, wrong types
and out-of-range values raise ``ParamError`` naming the key, the value and what is allowed.
"""
import re
from typing import Any, Callable, NamedTuple

import yaml

from .cosmology import WMAP5, Cosmology
from .schemes import SCHEMES


class ParamError(ValueError):
    pass


class Key(NamedTuple):
    default: Any
    allowed: str
    check: Callable[[Any], bool]


def number(lo=None, hi=None, lo_open=False, integer=False):
    def check(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return False
        if integer and not float(v).is_integer():
            return False
        if lo is not None and (v < lo or (lo_open and v == lo)):
            return False
        return hi is None or v <= hi
    return check


def one_of(*values):
    return lambda v: v in values


def boolean(v):
    return isinstance(v, bool)


def optional(check):
    return lambda v: v is None or check(v)


def number_list(v):
    return isinstance(v, list) and all(number()(x) for x in v)


COMMON = {
    "setup": Key(None, "the name of a setup", lambda v: isinstance(v, str)),
    "scheme": Key("hydro", f"one of {list(SCHEMES)}", one_of(*SCHEMES)),
    "dimension": Key(3, "1, 2 or 3", one_of(1, 2, 3)),
    "t_end": Key(1.0, "a number > 0", number(0, lo_open=True)),
    "output_times": Key(None, "a list of times in [0, t_end] (default [t_end])", number_list),
    "sigma": Key(1.0, "a number > 0 (cleaning damping, eq. 6)", number(0, lo_open=True)),
    "resistivity": Key(None, "null (the scheme's) or none, constant, pm05, tp13",
                       optional(one_of("none", "constant", "pm05", "tp13"))),
    "cleaning": Key(None, "null (the scheme's), true or false", optional(boolean)),
    "cleaning_speed": Key("fast", "fast (v_M = sqrt(c^2 + v_A^2), Tricco & Price) or signal (the "
                          "largest pair signal speed, as GCD+; solver/mhd.py)",
                          one_of("fast", "signal")),
    "alpha_B_max": Key(1.0, "a number in (0, 10] (resistivity switch ceiling)",
                       number(0, 10, lo_open=True)),
    "pm05_decay": Key("sound", "sound (tau = h/(0.2 c_s), the viscosity's, as the paper ran) or "
                      "fast (Price & Monaghan 2005: tau = h/(0.2 v_M))", one_of("sound", "fast")),
    "alpha_B_constant": Key(0.5, "a number >= 0 (alpha_B of 'constant' without eta)", number(0)),
    "eta": Key(None, "null or a number >= 0 (physical resistivity, code units)",
               optional(number(0))),
    "psi_divv_term": Key(True, "true or false (the -psi div v/2 term of eq. 7)", boolean),
    "beta_borve": Key(1.0, "a number in [0, 1] (Borve tensile correction)", number(0, 1)),
    "resolution": Key(32, "an integer >= 4 (particles across)", number(4, integer=True)),
    "seed": Key(0, "an integer >= 0", number(0, integer=True)),
    "threads": Key(2, "an integer >= 1", number(1, integer=True)),
    "gamma": Key(5.0 / 3.0, "a number > 1", number(1, lo_open=True)),
    "hfact": Key(1.2, "a number in [1, 2] (h = hfact (m/rho)^(1/d))", number(1.0, 2.0)),
    "h_tolerance": Key(1e-6, "a number in (0, 1e-2]", number(0, 1e-2, lo_open=True)),
    "courant": Key(0.3, "a number in (0, 1]", number(0, 1, lo_open=True)),
    "force_factor": Key(0.25, "a number in (0, 1]", number(0, 1, lo_open=True)),
    "dt_max": Key(None, "null or a number > 0", optional(number(0, lo_open=True))),
    "alpha_av_min": Key(0.5, "a number in [0, alpha_av_max]", number(0)),
    "alpha_av_max": Key(1.0, "a number in [alpha_av_min, 10]", number(0, 10)),
    "conductivity": Key(True, "true or false", boolean),
    "n_diagnostics": Key(50, "an integer >= 1 (diagnostics rows)", number(1, integer=True)),
    "checkpoint_seconds": Key(600.0, "a number >= 0 (wall time between checkpoints)", number(0)),
    "max_steps": Key(10_000_000, "an integer >= 1", number(1, integer=True)),
    "gravity": Key(False, "true or false (softened tree self-gravity)", boolean),
    "G": Key(1.0, "a number > 0 (Newton's constant in code units)", number(0, lo_open=True)),
    "opening_angle": Key(0.7, "a number in (0, 1.2] (Barnes-Hut theta)",
                         number(0, 1.2, lo_open=True)),
    "quadrupole": Key(True, "true or false (tree multipoles up to quadrupole; false: monopole)",
                      boolean),
    "opening_criterion": Key("relative", "relative (G M l^3 / r^5 <= alpha |a_old|, the error of "
                             "the quadrupole expansion; solver/gravity.py) or geometric (theta)",
                             one_of("geometric", "relative")),
    "opening_alpha": Key(1e-3, "a number > 0 (relative criterion tolerance)",
                         number(0, lo_open=True)),
    "pm_mesh": Key(0, "0 (tree gravity) or an integer >= 16 (TreePM: cells a side of the "
                   "long-range mesh, solver/pm.py)",
                   lambda v: v == 0 or number(16, integer=True)(v)),
    "eta_grav": Key(0.025, "a number in (0, 1] (dt = sqrt(2 eta eps / |a|))",
                    number(0, 1, lo_open=True)),
    # cosmological runs: timed by redshift (z_end set), physical coordinates, code units of
    # solver/units.py; the time variable is the age of the universe
    "z_start": Key(None, "null or a redshift > z_end (cosmological runs)", optional(number(0))),
    "z_end": Key(None, "null (an idealised run, timed by t_end) or a redshift >= 0",
                 optional(number(0))),
    "output_redshifts": Key(None, "null or a list of redshifts in [z_end, z_start]",
                            optional(number_list)),
    "cosmology": Key(dict(WMAP5), f"a mapping with the keys {sorted(WMAP5)}, numbers",
                     lambda v: isinstance(v, dict) and set(v) == set(WMAP5)
                     and all(number(0)(x) for x in v.values())),
    "max_dlna": Key(0.025, "a number in (0, 0.1] (largest step in ln a; the peculiar motion's "
                    "leapfrog error scales as its square)", number(0, 0.1, lo_open=True)),
    "z_soft_physical": Key(0.0, "a redshift >= 0 (softening comoving before it, physical after)",
                           number(0)),
}


def validate(user, setup_keys, setup_defaults):
    """Merge ``user`` over the setup's defaults and check every key."""
    spec = {**COMMON, **setup_keys}
    unknown = sorted(set(user) - set(spec))
    if unknown:
        raise ParamError(f"unknown parameter(s) {unknown} for setup '{user.get('setup')}'; "
                         f"allowed: {sorted(spec)}")
    p = {k: key.default for k, key in spec.items()}
    p.update(setup_defaults)
    p.update(user)
    for k, key in spec.items():
        if k == "output_times" and p[k] is None:
            continue
        if not key.check(p[k]):
            raise ParamError(f"parameter '{k}' = {p[k]!r} is not allowed: expected {key.allowed}")
    for k in ("resolution", "seed", "threads", "n_diagnostics", "max_steps", "dimension",
              "pm_mesh"):
        p[k] = int(p[k])
    p["t_start"] = 0.0
    if p["z_end"] is not None:
        _cosmological_times(p, user)
    if p["output_times"] is None:
        p["output_times"] = [p["t_end"]]
    p["output_times"] = sorted(float(t) for t in p["output_times"])
    bad = [t for t in p["output_times"] if t < p["t_start"] or t > p["t_end"]]
    if bad:
        raise ParamError(f"parameter 'output_times' = {bad} is not allowed: expected times in "
                         f"[{p['t_start']}, t_end = {p['t_end']}]")
    if p["alpha_av_min"] > p["alpha_av_max"]:
        raise ParamError(f"parameter 'alpha_av_min' = {p['alpha_av_min']} is not allowed: "
                         f"expected <= alpha_av_max = {p['alpha_av_max']}")
    return p


def _cosmological_times(p, user):
    """t_start, t_end and output_times (ages, code units) from z_start, z_end, output_redshifts."""
    for k in ("t_end", "output_times"):
        if k in user:
            raise ParamError(f"parameter '{k}' is not allowed with z_end: a cosmological run is "
                             "timed by z_start, z_end and output_redshifts")
    zs, ze = p["z_start"], p["z_end"]
    if zs is None or zs <= ze:
        raise ParamError(f"parameter 'z_start' = {zs!r} is not allowed: expected a redshift > "
                         f"z_end = {ze}")
    zout = sorted(p["output_redshifts"] or [ze], reverse=True)
    bad = [z for z in zout if not ze <= z <= zs]
    if bad:
        raise ParamError(f"parameter 'output_redshifts' = {bad} is not allowed: expected "
                         f"redshifts in [z_end = {ze}, z_start = {zs}]")
    cosmo = Cosmology(**p["cosmology"])
    p["t_start"] = cosmo.time(zs)
    p["t_end"] = cosmo.time(ze)
    p["output_times"] = [cosmo.time(z) for z in zout]
    p["output_redshifts"] = zout


def settable(p):
    """The parameters a user may write in a parameter file: ``p`` without the derived ones
    (t_start; t_end and output_times of a cosmological run, which come from its redshifts)."""
    derived = {"t_start"} | ({"t_end", "output_times"} if p["z_end"] is not None else set())
    return {k: v for k, v in p.items() if k not in derived}


# a number as YAML 1.2 and Python's float() write it: 1e-6, 1.0e8, 5E+2, .5, -2.5e-3 (YAML 1.1,
# which PyYAML's safe_load follows, wants a dot and a signed exponent, so `1e-6` and `1.0e8` came
# out as strings); .inf, -.inf and .nan as YAML writes them (a bare inf or nan stays a string)
NUMBER = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)")


class NumberLoader(yaml.SafeLoader):
    """yaml.SafeLoader reading every plain NUMBER scalar as a number: the YAML 1.1 ints (2, -1)
    stay ints, the rest (1e-6, 1.0e8, 5E+2) are floats; quoted scalars stay strings."""


NumberLoader.add_implicit_resolver("tag:yaml.org,2002:float",
                                   re.compile(f"^(?:{NUMBER.pattern})$"), list("-+.0123456789"))


def load_yaml(text_or_stream):
    """yaml.safe_load with NumberLoader: parameter and scale files, path levels key~value."""
    return yaml.load(text_or_stream, Loader=NumberLoader)


def load(path):
    with open(path) as f:
        user = load_yaml(f) or {}
    if not isinstance(user, dict):
        raise ParamError(f"{path}: a parameter file is a mapping of keys to values")
    return user
