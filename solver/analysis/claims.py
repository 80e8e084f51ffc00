"""The reproduction scorecard: every checkable claim of the paper, measured on the DAG's tables
at the scale run, with a computed verdict (``claims.csv``; rule ``claims``).

``measure(files)`` reads the runs' tables and snapshots into one flat dict of numbers (NaN where
a run is not configured); ``score(m)`` turns that dict into the scorecard, one row per claim:
section, claim, paper (the paper's value), ours, verdict and, where it does not hold, the reason.
The verdicts follow from the numbers and the tolerances below, never from text:

* "~X" and "an order of magnitude" mean the nearest power of ten: |log10(ours / X)| <= 0.5
  (ORDER_DEX), so "~1e-6 G" holds from 3.2e-7 to 3.2e-6 G and "an order of magnitude
  reduction" holds for a factor of 3.2 or more;
* "a factor of ~5" means within a factor of 2 (FACTOR_DEX);
* "a few per cent" means below 10% (FEW_PER_CENT), of h_G |div B| / |B| in the paper's
  convention (h_G = 2h, analysis.divb_error_paper);
* "M200 = 1.51e14 in all six runs": each within 10% of 1.51e14 (the zoom's selection tolerance,
  issue 15) and all within 1% of each other (the paper's three digits agree);
* the same cluster at both resolutions: M200 within 5%, centres within 0.1 r200 (issue 15);
* I_R - I_X slopes "close to unity": within 0.1 of 1 (the paper's six lie within 0.09).

A claim on an absolute amplitude of the cluster (field, resistivity, X-ray luminosity) is "not
comparable at this scale" unless the standard runs' cluster is the paper's (M200 within 10% of
1.51e14); the verdicts on ratios between schemes and resolutions stand at every scale.

The divergence error of the idealised tests is measured where the field is disturbed: in the
blast over the particles with |rho/rho0 - 1| > 5% (a mean over all is dominated by the
untouched uniform field), in the Orszag-Tang vortex over all particles. Three measures are
reported, since the paper does not say which it meant: the mean of the log, the 90th
percentile of the log and the linear mean; in the blast also with the cleaned runs at GCD+'s
cleaning speed (``cleaning_speed: signal``, solver/mhd.py), the paper's code's choice.
"""
import h5py
import numpy as np
import pandas as pd

from . import PAPER_H
from .mhd_tests import divb_ratio, read_mhd_gas

HOLDS, FAILS, NOT_COMPARABLE = "holds", "does not hold", "not comparable at this scale"
ORDER_DEX = 0.5
FACTOR_DEX = np.log10(2.0)
FEW_PER_CENT = 0.1
PAPER_M200 = 1.51e14  # Msun, sec. 4
M200_TOLERANCE = 0.10
M200_SPREAD = 0.01
SAME_CLUSTER_M200 = 0.05
SAME_CLUSTER_CENTRE = 0.1  # r200
DISTURBED = 0.05  # |rho/rho0 - 1| above which a blast particle counts as disturbed
BLAST_RHO0 = 1.0  # solver/setups/blast.py
CENTRAL = 0.1  # r200: the "central" field is the mean over the profile bins inside it
PAPER_GAS_MASS = {"std": 1.26e8, "high": 1.6e7}  # Msun, the paper's gas particles (secs 4, 4.2)
IDEALISED = ("standard", "pm05_cleaned", "tp13_cleaned")
CLEANED = ("pm05_cleaned", "tp13_cleaned")
CLUSTER = ("standard", "control", "constant", "cleaned", "pm05_cleaned", "tp13_cleaned")
NAN = float("nan")


# --- measuring ------------------------------------------------------------------------------
def divergence_measures(path, disturbed_only=False):
    """log-mean, 90th percentile of the log and linear mean of h_G |div B| / |B| (the paper's
    convention) of a 2D MHD snapshot, over the particles with |rho/rho0 - 1| > DISTURBED when
    ``disturbed_only``; with the median alpha_B over the same particles."""
    g = read_mhd_gas(path)
    keep = np.ones(len(g["Density"]), bool)
    if disturbed_only:
        keep = np.abs(g["Density"] / BLAST_RHO0 - 1.0) > DISTURBED
    ratio = PAPER_H * divb_ratio(g["SmoothingLength"][keep], g["DivB"][keep],
                                 g["MagneticField"][keep])
    log = np.log10(np.maximum(ratio, 1e-300))
    return {"divb_logmean": float(log.mean()), "divb_p90": float(np.percentile(log, 90)),
            "divb_linmean": float(ratio.mean()), "alpha_B_median":
            float(np.median(g["AlphaB"][keep])), "time": g["time"],
            "fraction": float(keep.mean())}


def _central(profiles, key):
    """n_gas-weighted mean of a profile column over the bins inside CENTRAL r200 (its gas)."""
    df = profiles[(profiles["r_hi_kpc"] <= CENTRAL * profiles["r200_kpc"]) &
                  (profiles["n_gas"] > 0)]
    return float(np.average(df[key], weights=df["n_gas"])) if len(df) else NAN


def _within_r200(profiles, key):
    df = profiles[(profiles["r_hi_kpc"] <= profiles["r200_kpc"]) & (profiles["n_gas"] > 0)]
    return float(np.average(df[key], weights=df["n_gas"])) if len(df) else NAN


def measure(files):
    """The numbers the scorecard needs, from the DAG's files. ``files`` maps names to paths
    (any missing name gives NaN): ot_{scheme}, blast_{scheme} (final.h5; blast_{scheme}_signal
    with cleaning_speed signal for the cleaned schemes), st1b_{scheme}
    (shocktube_1b_profile.csv), history_{scheme}, profiles_{scheme} (standard cluster runs),
    high_slices_{scheme}, high_profiles_{scheme} (high runs), emission_maps, emission_fits
    (the high Cleaned run), gas_mass_standard and gas_mass_high (a cluster snapshot of each
    resolution)."""
    m = {}
    for test, disturbed in (("ot", False), ("blast", True)):
        for s in [*IDEALISED, *(f"{c}_signal" for c in CLEANED)]:
            if f"{test}_{s}" in files:
                for k, v in divergence_measures(files[f"{test}_{s}"], disturbed).items():
                    m[f"{test}.{s}.{k}"] = v
    for s in IDEALISED:
        if f"st1b_{s}" in files:
            df = pd.read_csv(files[f"st1b_{s}"])
            ref = np.abs(df["By_ref"])
            m[f"st1b.{s}.l1_By_rel"] = float(np.mean(np.abs(df["By"] - df["By_ref"])) /
                                             ref.mean())
            m[f"st1b.{s}.overshoot"] = float((np.abs(df["By"]).max() - ref.max()) / ref.max())
    for s in CLUSTER:
        if f"history_{s}" in files:
            z0 = pd.read_csv(files[f"history_{s}"]).sort_values("redshift").iloc[0]
            m[f"std.{s}.m200"] = float(z0["m200_msun"])
            m[f"std.{s}.r200"] = float(z0["r200_kpc"])
            m[f"std.{s}.centre"] = np.array([z0[f"centre_{a}_kpc"] for a in "xyz"], float)
            m[f"std.{s}.divb"] = float(z0["mean_log_divb_error"]) + np.log10(PAPER_H)
        if f"profiles_{s}" in files:
            prof = pd.read_csv(files[f"profiles_{s}"])
            m[f"std.{s}.B_centre"] = _central(prof, "B_gauss")
            m[f"std.{s}.eta_r200"] = _within_r200(prof, "eta_cm2_s")
            m[f"std.{s}.alpha_B_r200"] = _within_r200(prof, "alpha_B")
    for s in ("cleaned", "pm05_cleaned"):
        if f"high_slices_{s}" in files:
            with h5py.File(files[f"high_slices_{s}"], "r") as f:
                m[f"high.{s}.m200"] = float(f.attrs["m200_msun"])
                m[f"high.{s}.centre"] = np.array(f.attrs["centre_kpc"], float)
                m[f"high.{s}.B_peak"] = float(np.nanmax(f["B_gauss"][...]))
        if f"high_profiles_{s}" in files:
            prof = pd.read_csv(files[f"high_profiles_{s}"])
            m[f"high.{s}.B_centre"] = _central(prof, "B_gauss")
            m[f"high.{s}.eta_r200"] = _within_r200(prof, "eta_cm2_s")
            m[f"high.{s}.alpha_B_r200"] = _within_r200(prof, "alpha_B")
    if "emission_maps" in files:
        with h5py.File(files["emission_maps"], "r") as f:
            m["emission.L_X500"] = float(f.attrs["L_X500_erg_s"])
            m["emission.peak_I_X"] = max(float(f.attrs[f"peak_I_X_{p}"])
                                         for p in ("xy", "xz", "yz"))
    if "emission_fits" in files:
        fits = pd.read_csv(files["emission_fits"])
        for subset in ("all", "faint"):
            m[f"emission.slopes_{subset}"] = fits.loc[fits["subset"] == subset,
                                                      "slope"].to_numpy(float)
    for res, prefix in (("standard", "std"), ("high", "high")):
        if f"gas_mass_{res}" in files:
            with h5py.File(files[f"gas_mass_{res}"], "r") as f:
                m[f"{prefix}.gas_mass"] = float(f["PartType0/Masses"][0]) * 1e10
    return m


# --- scoring --------------------------------------------------------------------------------
def _get(m, key):
    v = m.get(key, NAN)
    return v if isinstance(v, np.ndarray) else float(v)


def _dex(a, b):
    return float(np.log10(a / b)) if a > 0 and b > 0 else NAN


def _fmt(x, digits=3):
    return "n/a" if not np.isfinite(x) else f"{x:.{digits}g}"


class _Card:
    """Collects the rows; ``add`` takes the verdict inputs and writes the row. A cluster claim
    that does not hold gives, in its reason, the M200 and gas particle mass of the runs it is
    about (``resolution``: std or high) beside the paper's particle mass."""

    def __init__(self, m):
        self.m, self.rows = m, []
        self.m200, self.context = {}, {}
        for res, schemes in (("std", CLUSTER), ("high", ("cleaned", "pm05_cleaned"))):
            masses = [x for x in (_get(m, f"{res}.{s}.m200") for s in schemes) if np.isfinite(x)]
            self.m200[res] = float(np.median(masses)) if masses else NAN
            self.context[res] = (f"; here M200 = {_fmt(self.m200[res])} Msun, gas particles "
                                 f"{_fmt(_get(m, f'{res}.gas_mass'), 2)} Msun (paper "
                                 f"{_fmt(PAPER_GAS_MASS[res], 2)})")
        self.paper_cluster = abs(self.m200["std"] / PAPER_M200 - 1.0) <= M200_TOLERANCE

    def add(self, section, claim, paper, ours, ok, reason, absolute=False, values=(),
            resolution="std"):
        if any(not np.all(np.isfinite(v)) for v in values):
            verdict, why = NOT_COMPARABLE, ("not measured: a run is not configured, or the "
                                            "region holds no gas at this resolution")
            ours = "n/a"
        elif absolute and not self.paper_cluster:
            verdict = NOT_COMPARABLE
            why = (f"the cluster has M200 = {_fmt(self.m200['std'])} Msun, not the paper's "
                   f"{PAPER_M200:.3g} (within {M200_TOLERANCE:.0%})")
        elif ok:
            verdict, why = HOLDS, ""
        else:
            verdict, why = FAILS, reason + (self.context[resolution]
                                            if section.startswith("4") else "")
        self.rows.append({"section": section, "claim": claim, "paper": paper, "ours": ours,
                          "verdict": verdict, "reason": why})


def _idealised(card, m):
    for test, section, name in (("ot", "3.1", "Orszag-Tang"), ("blast", "3.2", "blast")):
        where = "all particles" if test == "ot" else f"|rho/rho0 - 1| > {DISTURBED:.0%}"
        speeds = [("", "")] + ([("_signal", "; cleaning at GCD+'s speed, max v_sig")]
                               if test == "blast" else [])
        for suffix, how in speeds:
            for k, label, linear in (("divb_logmean", "mean log", False),
                                     ("divb_p90", "90th percentile of the log", False),
                                     ("divb_linmean", "linear mean", True)):
                std = _get(m, f"{test}.standard.{k}")
                cut = [(_dex(std, _get(m, f"{test}.{s}{suffix}.{k}")) if linear else
                        std - _get(m, f"{test}.{s}{suffix}.{k}")) for s in CLEANED]
                card.add(section, f"Cleaning lowers the divergence error by an order of "
                                  f"magnitude ({name}, {label} over {where}{how})",
                         "1 dex lower", f"PM05 cleaned {_fmt(cut[0], 2)} dex, TP13 cleaned "
                                        f"{_fmt(cut[1], 2)} dex lower",
                         min(cut) >= 1.0 - ORDER_DEX,
                         f"the reduction is {_fmt(min(cut), 2)} dex, not within "
                         f"{ORDER_DEX} of 1", values=cut)
        p90 = [_get(m, f"{test}.{s}.divb_p90") for s in ("pm05_cleaned", "tp13_cleaned")]
        card.add(section, f"With cleaning, div B stays within a few per cent of |B| ({name}; "
                          f"90th percentile of h_G|div B|/|B| over {where})",
                 f"< {FEW_PER_CENT:.0%}",
                 f"PM05 cleaned {_fmt(10 ** p90[0], 2)}, TP13 cleaned {_fmt(10 ** p90[1], 2)}",
                 max(p90) < np.log10(FEW_PER_CENT),
                 f"the 90th percentile reaches {_fmt(10 ** max(p90), 2)}", values=p90)
        a = [_get(m, f"{test}.{s}.alpha_B_median") for s in ("pm05_cleaned", "tp13_cleaned")]
        card.add(section, f"TP13's alpha_B stays below PM05's away from shocks ({name}, median "
                          f"over {where})", "TP13 < PM05",
                 f"PM05 {_fmt(a[0], 2)}, TP13 {_fmt(a[1], 2)}", a[1] < a[0],
                 "TP13's median alpha_B is not below PM05's", values=a)
    l1 = [_get(m, f"st1b.{s}.l1_By_rel") for s in ("pm05_cleaned", "tp13_cleaned")]
    card.add("App. A", "PM05 cleaned and TP13 cleaned are in reasonable agreement with the grid "
                       "code in shock tube 1b (L1 of By / mean |By_ref|)",
             f"< {FEW_PER_CENT:.0%}", f"PM05 cleaned {_fmt(l1[0], 2)}, TP13 cleaned "
                                      f"{_fmt(l1[1], 2)}",
             max(l1) < FEW_PER_CENT, f"the L1 error reaches {_fmt(max(l1), 2)}", values=l1)
    over = [_get(m, f"st1b.{s}.overshoot") for s in ("pm05_cleaned", "tp13_cleaned")]
    card.add("App. A", "PM05 cleaned overshoots By less than TP13 cleaned (max |By| over "
                       "Athena++'s, relative)", "PM05 < TP13",
             f"PM05 cleaned {_fmt(over[0], 2)}, TP13 cleaned {_fmt(over[1], 2)}",
             over[1] > 0 and over[0] < over[1],
             "TP13 cleaned does not overshoot Athena++'s maximum" if over[1] <= 0 else
             "PM05 cleaned's overshoot is not the smaller", values=over)


def _cluster(card, m):
    masses = np.array([_get(m, f"std.{s}.m200") for s in CLUSTER])
    card.add("4", "All six schemes give a cluster of M200 = 1.51e14 Msun",
             "1.51e14 Msun", f"{_fmt(np.min(masses))} - {_fmt(np.max(masses))} Msun",
             bool(np.all(np.abs(masses / PAPER_M200 - 1.0) <= M200_TOLERANCE)),
             f"not all within {M200_TOLERANCE:.0%} of 1.51e14", values=[masses])
    spread = float(np.max(masses) / np.min(masses) - 1.0)
    card.add("4", "The scheme has negligible impact on M200 (all six the same)",
             f"spread < {M200_SPREAD:.0%}", f"spread {spread:.1%}", spread <= M200_SPREAD,
             f"the six M200 differ by {spread:.1%}", values=[spread])
    for schemes, value, text in ((("control", "constant"), 1e-6, "Control and Constant"),
                                 (("tp13_cleaned",), 1e-10, "TP13 cleaned")):
        b = [_get(m, f"std.{s}.B_centre") for s in schemes]
        off = [_dex(x, value) for x in b]
        card.add("4", f"|B| reaches ~{value:.0e} G in {text} (centre, < {CENTRAL} r200)",
                 f"~{value:.0e} G", ", ".join(f"{_fmt(x, 2)} G" for x in b),
                 max(np.abs(off)) <= ORDER_DEX,
                 f"{_fmt(max(np.abs(off)), 2)} dex from {value:.0e} G", absolute=True,
                 values=b)
    d = [_get(m, f"std.{s}.divb") for s in ("cleaned", "pm05_cleaned", "tp13_cleaned")]
    card.add("4", "Cleaning keeps the divergence error to a few per cent inside the cluster "
                  "(10^<log10 h_G|div B|/|B|> within r200, z = 0)", f"< {FEW_PER_CENT:.0%}",
             ", ".join(_fmt(10 ** x, 2) for x in d), max(d) < np.log10(FEW_PER_CENT),
             f"up to {_fmt(10 ** max(d), 2)}", values=d)
    eta = {s: _get(m, f"std.{s}.eta_r200") for s in CLUSTER}
    r = _dex(eta["tp13_cleaned"], eta["pm05_cleaned"])
    card.add("4", "TP13 applies an order of magnitude more resistivity than PM05 (mean eta "
                  "within r200, TP13 cleaned / PM05 cleaned)", "~10x",
             f"{_fmt(10 ** r, 2)}x", abs(r - 1.0) <= ORDER_DEX,
             f"the ratio is {_fmt(10 ** r, 2)}", values=[r])
    r = _dex(eta["pm05_cleaned"], eta["constant"])
    card.add("4", "PM05 applies resistivity of a similar level to Constant's 6.4e27 cm^2/s "
                  "(PM05 cleaned's mean eta within r200)", "~6.4e27 cm^2/s",
             f"{_fmt(eta['pm05_cleaned'], 2)} cm^2/s", abs(r) <= ORDER_DEX,
             f"{_fmt(r, 2)} dex from Constant's", absolute=True, values=[r])
    r = _dex(eta["standard"], eta["pm05_cleaned"])
    card.add("4", "Cleaning lowers the applied resistivity by a factor of ~5 (Standard / PM05 "
                  "cleaned, mean eta within r200)", "~5x", f"{_fmt(10 ** r, 2)}x",
             abs(r - np.log10(5.0)) <= FACTOR_DEX, f"the ratio is {_fmt(10 ** r, 2)}",
             values=[r])
    d = _get(m, "std.control.divb")
    card.add("4", "Control's divergence is ~10x |B| at z = 0 (10^<log10 h_G|div B|/|B|> "
                  "within r200)", "~10", _fmt(10 ** d, 2), abs(d - 1.0) <= ORDER_DEX,
             f"it is {_fmt(10 ** d, 2)}", values=[d])


def _high(card, m):
    for s, label in (("cleaned", "Cleaned"), ("pm05_cleaned", "PM05 cleaned")):
        dm = _get(m, f"high.{s}.m200") / _get(m, f"std.{s}.m200") - 1.0
        dc = float(np.linalg.norm(_get(m, f"high.{s}.centre") - _get(m, f"std.{s}.centre")) /
                   _get(m, f"std.{s}.r200"))
        card.add("4.2", f"The high-resolution {label} run is the same cluster (M200 within "
                        f"{SAME_CLUSTER_M200:.0%}, centre within {SAME_CLUSTER_CENTRE} r200 "
                        f"of the standard run's)", "the same cluster",
                 f"M200 {dm:+.1%}, centre {dc:.2f} r200",
                 abs(dm) <= SAME_CLUSTER_M200 and dc <= SAME_CLUSTER_CENTRE,
                 f"M200 differs by {dm:+.1%} and the centre by {dc:.2f} r200", values=[dm, dc],
                 resolution="high")
    for key, value, text in (("high.cleaned.B_centre", 1.5e-6, "a centre of 1.5 uG in the "
                                                              "high-resolution Cleaned run"),
                             ("high.cleaned.B_peak", 2.5e-6, "a central peak of 2.5 uG in "
                                                            "the high-resolution Cleaned run "
                                                            "(slice maximum)"),
                             ("high.pm05_cleaned.B_centre", 1.6e-8, "a centre of 0.016 uG in "
                                                                    "high-resolution PM05 "
                                                                    "cleaned")):
        b = _get(m, key)
        off = _dex(b, value)
        card.add("4.2", f"|B| reaches {text}", f"{value:.2g} G", f"{_fmt(b, 2)} G",
                 abs(off) <= ORDER_DEX, f"{_fmt(off, 2)} dex from {value:.2g} G",
                 absolute=True, values=[b], resolution="high")
    r = _dex(_get(m, "high.pm05_cleaned.eta_r200"), _get(m, "std.pm05_cleaned.eta_r200"))
    a = _dex(_get(m, "high.pm05_cleaned.alpha_B_r200"), _get(m, "std.pm05_cleaned.alpha_B_r200"))
    card.add("4.2", "PM05's resistivity rises ~10x from standard to high resolution (PM05 "
                    "cleaned, mean eta within r200)", "~10x", f"{_fmt(10 ** r, 2)}x",
             abs(r - 1.0) <= ORDER_DEX,
             f"the ratio is {_fmt(10 ** r, 2)}, alpha_B's {_fmt(10 ** a, 2)} (eta ~ alpha_B "
             f"v_sig r_ij / 2: the rest is the signal speed and the smaller h)", values=[r],
             resolution="high")


def _emission(card, m):
    lx = _get(m, "emission.L_X500")
    off = _dex(lx, 3.11e44)
    card.add("4.3", "L_X,500 = 3.11e44 erg/s (high-resolution Cleaned)", "3.11e44 erg/s",
             f"{_fmt(lx)} erg/s", abs(off) <= FACTOR_DEX,
             f"{_fmt(off, 2)} dex from 3.11e44 (tolerance a factor 2)", absolute=True,
             values=[lx], resolution="high")
    ix = _get(m, "emission.peak_I_X")
    off = _dex(ix, 1e-3)
    card.add("4.3", "The X-ray intensity peaks at ~1e-3 erg/s/cm^2 (Fig. 11)", "~1e-3",
             _fmt(ix, 2), abs(off) <= ORDER_DEX, f"{_fmt(off, 2)} dex from 1e-3",
             absolute=True, values=[ix], resolution="high")
    for subset, lo, hi, text in (("all", 0.914, 0.934, "all pixels"),
                                 ("faint", 0.998, 1.024, "I_X <= 1e-4")):
        s = np.asarray(m.get(f"emission.slopes_{subset}", [NAN]), float)
        s = s if len(s) else np.array([NAN])
        card.add("4.3", f"The I_R - I_X slopes are close to unity in the three planes ({text})",
                 f"{lo} - {hi}", ", ".join(_fmt(x, 3) for x in s),
                 bool(np.all(np.abs(s - 1.0) <= 0.1)),
                 f"a slope is {_fmt(s[np.argmax(np.abs(s - 1.0))], 3)}, more than 0.1 from 1",
                 values=[s], resolution="high")


def claims_table(**files):
    """The scorecard from the DAG's files (``measure``'s names): rule ``claims``."""
    return score(measure(files))


def score(m):
    """The scorecard of the measurements ``m`` (``measure``): a DataFrame with columns
    section, claim, paper, ours, verdict, reason."""
    card = _Card(m)
    _idealised(card, m)
    _cluster(card, m)
    _high(card, m)
    _emission(card, m)
    return pd.DataFrame(card.rows, columns=["section", "claim", "paper", "ours", "verdict",
                                            "reason"])
