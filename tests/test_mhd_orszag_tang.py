"""Orszag-Tang vortex at CI resolution (64 particles per row, 64 x 74 = 4736, t = 1): the
divergence error with and without cleaning (the paper's Fig. 2 and the issue's requirement),
where each resistivity switch acts, and energy conservation."""
import numpy as np
import pandas as pd
import pytest

from solver.integrate import run
from solver.setups import resolve
from tests.conftest import energy_drift, read

RUNS = {  # name: (scheme, extra parameters)
    "standard": ("standard", {}),
    "pm05_cleaned": ("pm05_cleaned", {}),
    "tp13_cleaned": ("tp13_cleaned", {}),
    "standard_no_borve": ("standard", {"beta_borve": 0.0}),
}
C_DECAY = 0.2  # switches.DECAY_C: PM05's alpha_B relaxes on tau = h/(C c)


pytestmark = pytest.mark.usefixtures("serial")  # tests/conftest.py


@pytest.fixture(scope="module")
def ot(tmp_path_factory):
    """name -> (final snapshot, diagnostics) of each run, shared by the tests of this module."""
    base = tmp_path_factory.mktemp("orszag_tang")
    out = {}
    for name, (scheme, extra) in RUNS.items():
        p, setup = resolve({"setup": "orszag_tang", "scheme": scheme, "resolution": 64,
                            "t_end": 1.0, "output_times": [1.0], "n_diagnostics": 10, **extra})
        run(p, base / name, setup.make_state, log=lambda *_: None)
        out[name] = read(base / name / "final.h5"), pd.read_csv(base / name / "diagnostics.csv")
    return out


def test_cleaning_lowers_the_divergence_error(ot):
    """Mean of log10(h |div B|/|B|) over the particles at t = 1 (eq. 8 with Monaghan's h):
    measured -1.80 (standard), -2.43 (PM05 cleaned), -2.36 (TP13 cleaned), i.e. 0.63 and 0.56
    dex lower with cleaning (the paper: "an order of magnitude" at 1024 per row). At t = 0 the
    lattice gives -17 (round-off); at 128 per row -2.10, -2.61, -2.62, the gap narrowing to
    0.5 dex as standard's error falls faster with h. Bound: at least 0.5 dex lower (the
    issue's requirement), and the cleaned runs keep h|div B|/|B| at the per-cent level or
    below (mean log < -2; the paper's "a few per cent" uses h_G = 2h, +0.3 dex)."""
    std = ot["standard"][1]["mean_log_divb_error"].iloc[-1]
    for name in ("pm05_cleaned", "tp13_cleaned"):
        cleaned = ot[name][1]["mean_log_divb_error"].iloc[-1]
        assert cleaned < std - 0.5, (name, cleaned, std)
        assert cleaned < -2.0


def switch_regions(snap):
    """alpha_B, a mask of particles away from shocks and the ratio v_A/c of each particle
    (c the sound speed, PM05's decay speed: switches.py, pm05_decay).

    Away from shocks: the viscosity switch at its floor (alpha_AV < 0.52 with alpha_min = 0.5:
    no compression for several decay times h/(0.2 c); half of the particles at t = 1)."""
    g = snap["Gamma"]
    b2 = np.sum(snap["MagneticField"] ** 2, axis=1)
    c = np.sqrt(g * (g - 1.0) * snap["InternalEnergy"])
    return snap["AlphaB"], snap["AlphaAV"] < 0.52, np.sqrt(b2 / snap["Density"]) / c


def test_resistivity_switches_away_from_shocks(ot):
    """Away from shocks both switches scale with h |grad B|: TP13 sets alpha_B = h|grad B|/|B|
    and PM05 relaxes to alpha_B = |curl B| h/(C sqrt(rho) c), so PM05/TP13 = (|curl B|/
    |grad B|) (v_A/c)/C with C = 0.2 and |curl B|/|grad B| = 1.0 (measured median) in this
    flow: the two cross where v_A/c = C. Where the field is dynamically important
    (v_A/c > C: 57% of the quiet particles) TP13 applies less resistivity than PM05, the
    paper's "less away from [shocks]": measured medians TP13 0.174, PM05 0.252 (ratio 0.69;
    bound < 0.85). Where the field is weak (v_A/c < 0.1, 6% of all particles) TP13,
    normalised by |B|, applies more (the weak-field regime the paper is about): TP13 0.54,
    PM05 0.21 (bound: ratio > 1.5). Over all quiet particles the two medians are about equal
    at this resolution (TP13 0.244, PM05 0.249), so "TP13 below PM05 away from shocks" holds
    only with the strong-field condition."""
    ab_pm, quiet_pm, r_pm = switch_regions(ot["pm05_cleaned"][0])
    ab_tp, quiet_tp, r_tp = switch_regions(ot["tp13_cleaned"][0])
    strong_pm, strong_tp = quiet_pm & (r_pm > C_DECAY), quiet_tp & (r_tp > C_DECAY)
    assert np.median(ab_tp[strong_tp]) < 0.85 * np.median(ab_pm[strong_pm])
    weak_pm, weak_tp = quiet_pm & (r_pm < 0.1), quiet_tp & (r_tp < 0.1)
    assert np.median(ab_tp[weak_tp]) > 1.5 * np.median(ab_pm[weak_pm])


def test_energy_conservation(ot):
    """Total energy (kinetic + thermal + magnetic + psi) over t = [0, 1]: viscosity,
    conductivity and resistivity move energy into heat and the stress-tensor force, the
    induction equation and the hyperbolic cleaning conserve it, but the Borve term
    -beta_hat B (div B)/rho (beta_hat = 1, the paper's choice) does work sum m v.B (div B)/rho
    that nothing balances. Measured max |E - E0|/E0: 1.12% (standard), 0.44% (PM05 cleaned),
    0.56% (TP13 cleaned), and 0.046% for standard with beta_hat = 0. So the loss is the Borve
    work, which scales with the div B error: bounds 2% for standard, 1% for the cleaned runs
    and less than standard's. With beta_hat = 0 the scheme is conservative and what is left is
    the time integration with individual steps; bound 0.3%: by t = 1 the dissipation has turned
    30% of the total energy into heat (7.5% of it from the field), so a 1% imbalance between
    what viscosity and resistivity take and the heating they give, or a 4% one in the magnetic
    part alone, would exceed it."""
    drift = {name: energy_drift(ot[name][1]) for name in RUNS}
    assert drift["standard"] < 0.02
    assert drift["pm05_cleaned"] < 0.01 and drift["tp13_cleaned"] < 0.01
    assert max(drift["pm05_cleaned"], drift["tp13_cleaned"]) < drift["standard"]
    assert drift["standard_no_borve"] < 0.003
