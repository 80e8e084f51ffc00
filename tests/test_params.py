"""Parameter files: defaults, and clear errors naming the key, the value and what is allowed."""
import subprocess
import sys

import pytest

import yaml

from solver.params import ParamError, load, load_yaml, settable
from solver.setups import SETUPS, resolve


def test_only_setup_is_required():
    p, _ = resolve({"setup": "sod"})
    assert p["gamma"] == 1.4 and p["dimension"] == 1 and p["output_times"] == [p["t_end"]]
    assert p["hfact"] == 1.2 and p["alpha_av_min"] == 0.5 and p["alpha_av_max"] == 1.0


@pytest.mark.parametrize("user,words", [
    ({"setup": "sod", "resolutoin": 10}, ["resolutoin", "allowed"]),
    ({"setup": "nope"}, ["setup", "nope", "sedov"]),
    ({"setup": "sod", "t_end": -1}, ["t_end", "-1", "> 0"]),
    ({"setup": "sod", "t_end": "soon"}, ["t_end", "soon"]),
    ({"setup": "sod", "sigma": 0}, ["sigma", "> 0"]),
    ({"setup": "sod", "scheme": "magic"}, ["scheme", "magic", "hydro"]),
    ({"setup": "sod", "output_times": [0.1, 0.5]}, ["output_times", "0.5"]),
    ({"setup": "sod", "left": {"rho": -1}}, ["left", "rho > 0"]),
    ({"setup": "sedov", "resolution": 2.5}, ["resolution", "2.5", "integer"]),
])
def test_bad_values_are_named(user, words):
    with pytest.raises(ParamError) as err:
        resolve(user)
    for w in words:
        assert w in str(err.value)


def test_cli_reports_bad_file(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("setup: sod\ncourant: 7\n")
    out = subprocess.run([sys.executable, "-m", "solver", "run", str(f), "--out",
                          str(tmp_path / "o")], capture_output=True, text=True)
    assert out.returncode == 2 and "courant" in out.stderr and "(0, 1]" in out.stderr
    assert not (tmp_path / "o").exists()


def test_cli_help_lists_subcommands():
    out = subprocess.run([sys.executable, "-m", "solver", "--help"], capture_output=True,
                         text=True)
    assert out.returncode == 0 and "run" in out.stdout and "defaults" in out.stdout


@pytest.mark.parametrize("setup", sorted(SETUPS))
def test_defaults_round_trip(setup):
    """`python -m solver defaults SETUP` is a valid parameter file giving the same run."""
    p, _ = resolve({"setup": setup})
    written = yaml.safe_load(yaml.safe_dump(settable(p)))
    assert resolve(written)[0] == p


def test_numbers_without_a_dot_or_a_signed_exponent(tmp_path):
    """1.0e8, 1e-6, 5E+2 (strings to YAML 1.1's safe_load) load as floats and validate."""
    f = tmp_path / "p.yaml"
    f.write_text("setup: shocktube\nleft: {rho: 1, P: 1.0e8}\nright: {rho: .125, P: 1E+3}\n"
                 "h_tolerance: 1e-6\nBx: 5E+2\nt_end: 2.5e-3\nresolution: 1e2\n")
    user = load(f)
    assert user["left"] == {"rho": 1, "P": 1.0e8} and isinstance(user["left"]["rho"], int)
    assert user["right"] == {"rho": 0.125, "P": 1000.0} and user["h_tolerance"] == 1e-6
    assert user["Bx"] == 500.0 and user["t_end"] == 0.0025
    for k in ("h_tolerance", "Bx", "t_end", "resolution"):
        assert type(user[k]) is float, (k, user[k])
    p, _ = resolve(user)
    assert p["left"]["P"] == 1.0e8 and p["h_tolerance"] == 1e-6 and p["resolution"] == 100


@pytest.mark.parametrize("text,value", [
    ("1e-6", 1e-6), ("-2.5e-3", -2.5e-3), (".5", 0.5), ("+1E+3", 1000.0), ("1.", 1.0),
    ("1.5", 1.5), ("1_000.5", 1000.5), (".inf", float("inf")), ("-.inf", float("-inf")),
    ("2", 2), ("-7", -7), ("ci", "ci"), ("pm05_cleaned", "pm05_cleaned"), ("inf", "inf"),
    ("1e", "1e"), ("e5", "e5"), ("1e-6s", "1e-6s"), ("'1e-6'", "1e-6"), ("results/a.h5",
    "results/a.h5"), ("true", True), ("null", None),
])
def test_load_yaml_scalars(text, value):
    """Numbers as float() writes them; ints stay ints; names, quoted scalars, paths, booleans
    and null as safe_load reads them."""
    got = load_yaml(text)
    assert got == value and type(got) is type(value), (text, got)
    assert type(load_yaml(".nan")) is float and load_yaml(".nan") != load_yaml(".nan")


@pytest.mark.parametrize("line,words", [
    ("h_tolerance: 1e-6x", ["h_tolerance", "1e-6x", "(0, 1e-2]"]),
    ("h_tolerance: '1e-6'", ["h_tolerance", "'1e-6'", "(0, 1e-2]"]),
    ("h_tolerance: 1e-1", ["h_tolerance", "0.1", "(0, 1e-2]"]),
    ("left: {rho: 1, P: lots}", ["left", "lots", "rho > 0"]),
])
def test_bad_numbers_in_a_file_are_named(tmp_path, line, words):
    f = tmp_path / "p.yaml"
    f.write_text(f"setup: shocktube\n{line}\n")
    with pytest.raises(ParamError) as err:
        resolve(load(f))
    for w in words:
        assert w in str(err.value), (w, str(err.value))
