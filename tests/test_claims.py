"""The scorecard's scorer (solver/analysis/claims.py): synthetic measurements on both sides of
each threshold give the verdicts the tolerances say, and missing runs are never a verdict."""
import numpy as np
import pandas as pd
import pytest

from solver.analysis import claims

SIX = claims.CLUSTER


def paper_like():
    """Measurements that reproduce every claim (the paper's own numbers where it gives them)."""
    m = {}
    for test in ("ot", "blast"):
        m[f"{test}.standard.divb_logmean"] = -1.0
        m[f"{test}.standard.divb_p90"] = -0.5
        m[f"{test}.standard.divb_linmean"] = 0.2
        for s in ("pm05_cleaned", "tp13_cleaned", "pm05_cleaned_signal", "tp13_cleaned_signal"):
            m[f"{test}.{s}.divb_logmean"] = -2.0
            m[f"{test}.{s}.divb_p90"] = -1.5
            m[f"{test}.{s}.divb_linmean"] = 0.02
        m[f"{test}.pm05_cleaned.alpha_B_median"] = 0.3
        m[f"{test}.tp13_cleaned.alpha_B_median"] = 0.05
    m.update({"st1b.pm05_cleaned.l1_By_rel": 0.03, "st1b.tp13_cleaned.l1_By_rel": 0.04,
              "st1b.pm05_cleaned.overshoot": 0.01, "st1b.tp13_cleaned.overshoot": 0.03})
    for s in SIX:
        m[f"std.{s}.m200"] = 1.51e14
        m[f"std.{s}.r200"] = 1100.0
        m[f"std.{s}.centre"] = np.zeros(3)
        m[f"std.{s}.divb"] = -2.0
        m[f"std.{s}.B_centre"] = 1e-7
    m["std.control.divb"] = 1.0
    m["std.control.B_centre"] = m["std.constant.B_centre"] = 1e-6
    m["std.tp13_cleaned.B_centre"] = 1e-10
    m.update({"std.pm05_cleaned.eta_r200": 6.4e27, "std.constant.eta_r200": 6.4e27,
              "std.tp13_cleaned.eta_r200": 6.4e28, "std.standard.eta_r200": 3.2e28,
              "std.control.eta_r200": 0.0, "std.cleaned.eta_r200": 0.0,
              "std.gas_mass": 1.26e8, "high.gas_mass": 1.6e7})
    for s in ("cleaned", "pm05_cleaned"):
        m[f"high.{s}.m200"] = 1.51e14
        m[f"high.{s}.centre"] = np.array([50.0, 0.0, 0.0])
    m.update({"high.cleaned.B_centre": 1.5e-6, "high.cleaned.B_peak": 2.5e-6,
              "high.pm05_cleaned.B_centre": 1.6e-8, "high.pm05_cleaned.eta_r200": 6.4e28,
              "emission.L_X500": 3.11e44, "emission.peak_I_X": 1e-3,
              "emission.slopes_all": np.array([0.914, 0.926, 0.934]),
              "emission.slopes_faint": np.array([0.998, 1.013, 1.024])})
    return m


def verdicts(m):
    card = claims.score(m)
    assert list(card.columns) == ["section", "claim", "paper", "ours", "verdict", "reason"]
    return card


def row(card, words):
    hit = card[card["claim"].str.contains(words, regex=False)]
    assert len(hit) == 1, (words, card["claim"].tolist())
    return hit.iloc[0]


def test_the_papers_own_numbers_hold_every_claim():
    card = verdicts(paper_like())
    assert (card["verdict"] == claims.HOLDS).all(), card[card["verdict"] != claims.HOLDS]
    assert (card["reason"] == "").all()
    assert len(card) >= 25


# (measurement, value that holds, value that does not, the claim's words): each just inside
# and just outside its tolerance
EDGES = [
    ("ot.tp13_cleaned.divb_logmean", -1.51, -1.49, "Orszag-Tang, mean log"),
    ("blast.pm05_cleaned.divb_p90", -1.01, -0.99, "blast, 90th percentile of the log over "
                                                  "|rho/rho0 - 1| > 5%)"),
    ("blast.tp13_cleaned.divb_linmean", 0.2 / 3.17, 0.2 / 3.15, "blast, linear mean over "
                                                                "|rho/rho0 - 1| > 5%)"),
    ("blast.pm05_cleaned_signal.divb_logmean", -1.51, -1.49, "blast, mean log over "
                                                             "|rho/rho0 - 1| > 5%; cleaning at"),
    ("ot.pm05_cleaned.divb_p90", -1.01, -0.99, "Orszag-Tang; 90th percentile of h_G"),
    ("blast.tp13_cleaned.alpha_B_median", 0.29, 0.31, "alpha_B stays below PM05's away from "
                                                      "shocks (blast"),
    ("st1b.tp13_cleaned.l1_By_rel", 0.099, 0.101, "reasonable agreement"),
    ("st1b.pm05_cleaned.overshoot", 0.029, 0.031, "overshoots By less"),
    ("std.cleaned.m200", 1.51e14 * 1.0099, 1.51e14 * 1.011, "negligible impact on M200"),
    ("std.control.B_centre", 3.1e-6, 3.2e-6, "1e-06 G in Control"),
    ("std.tp13_cleaned.B_centre", 3.17e-11, 3.15e-11, "1e-10 G in TP13"),
    ("std.pm05_cleaned.divb", -1.01, -0.99, "few per cent inside the cluster"),
    ("std.tp13_cleaned.eta_r200", 6.4e27 * 3.17, 6.4e27 * 3.15, "order of magnitude more "
                                                                "resistivity"),
    ("std.standard.eta_r200", 6.4e27 * 9.9, 6.4e27 * 10.1, "factor of ~5"),
    ("std.control.divb", 0.51, 0.49, "Control's divergence"),
    ("high.pm05_cleaned.m200", 1.51e14 * 1.049, 1.51e14 * 1.051, "high-resolution PM05 "
                                                                 "cleaned run is the same"),
    ("high.cleaned.centre", np.array([109.0, 0, 0]), np.array([111.0, 0, 0]),
     "high-resolution Cleaned run is the same"),
    ("high.cleaned.B_centre", 1.5e-6 * 3.15, 1.5e-6 * 3.17, "a centre of 1.5 uG"),
    ("high.pm05_cleaned.eta_r200", 6.4e27 * 3.17, 6.4e27 * 3.15, "rises ~10x"),
    ("emission.L_X500", 3.11e44 * 1.99, 3.11e44 * 2.01, "L_X,500"),
    ("emission.slopes_faint", np.array([1.0, 1.0, 1.099]), np.array([1.0, 1.0, 1.101]),
     "I_X <= 1e-4"),
]


@pytest.mark.parametrize("key, good, bad, words", EDGES, ids=[e[0] for e in EDGES])
def test_each_threshold_decides_its_verdict(key, good, bad, words):
    for value, verdict in ((good, claims.HOLDS), (bad, claims.FAILS)):
        m = paper_like()
        m[key] = value
        r = row(verdicts(m), words)
        assert r["verdict"] == verdict, (key, value, r.to_dict())
        assert (r["reason"] == "") == (verdict == claims.HOLDS)


def test_absolute_amplitudes_need_the_papers_cluster():
    """A cluster of half the paper's mass makes the field and luminosity claims not comparable;
    the ratios between schemes are still scored, and the mass claim fails with its reason."""
    m = paper_like()
    for s in SIX:
        m[f"std.{s}.m200"] = 0.75e14
    card = verdicts(m)
    assert row(card, "L_X,500")["verdict"] == claims.NOT_COMPARABLE
    assert "7.5e+13" in row(card, "L_X,500")["reason"]
    assert row(card, "1e-06 G in Control")["verdict"] == claims.NOT_COMPARABLE
    assert row(card, "order of magnitude more resistivity")["verdict"] == claims.HOLDS
    mass = row(card, "cluster of M200 = 1.51e14")
    assert mass["verdict"] == claims.FAILS and "within 10%" in mass["reason"]


def test_a_failing_cluster_claim_names_its_own_runs_resolution():
    """The reason of a claim that does not hold gives the M200 and gas particle mass of the
    runs it is about, beside the paper's particle mass at that resolution (secs 4, 4.2)."""
    m = paper_like()
    m.update({"std.gas_mass": 8.1e9, "high.gas_mass": 1.0e9, "std.control.divb": 0.2,
              "high.cleaned.B_centre": 1.5e-7, "high.cleaned.m200": 1.3e14,
              "high.pm05_cleaned.m200": 1.4e14})
    card = verdicts(m)
    std = row(card, "Control's divergence")["reason"]
    assert "M200 = 1.51e+14 Msun, gas particles 8.1e+09 Msun (paper 1.3e+08)" in std
    high = row(card, "a centre of 1.5 uG")["reason"]
    assert "M200 = 1.35e+14 Msun, gas particles 1e+09 Msun (paper 1.6e+07)" in high


def test_a_missing_run_is_not_a_verdict():
    m = paper_like()
    for key in [k for k in m if k.startswith(("high.", "emission."))]:
        del m[key]
    card = verdicts(m)
    late = card[card["section"].isin(["4.2", "4.3"])]
    assert (late["verdict"] == claims.NOT_COMPARABLE).all() and len(late) == 10
    assert (late["ours"] == "n/a").all() and late["reason"].str.startswith("not measured").all()
    assert (card[~card["section"].isin(["4.2", "4.3"])]["verdict"] == claims.HOLDS).all()


def test_divergence_measures_of_a_snapshot(tmp_path):
    """On a snapshot with a known h|div B|/|B| the three measures and the disturbed cut are
    exact: half the particles at rho = 1 (undisturbed), half at 1.5 with ratios 1e-3 and 1e-1."""
    from solver.io import write_snapshot
    from solver.state import Box, State
    n = 8
    st = State.allocate(n, Box.make(2, [0.0, 0.0], [1.0, 1.0], periodic=True), 1.4)
    st.pos[:, :2] = np.random.default_rng(0).random((n, 2))
    st.mass[:] = 1.0 / n
    st.rho[:] = [1.0] * 4 + [1.5] * 4
    st.h[:] = 0.1
    st.B[:, 0] = 1.0
    st.divB[:] = [1e-3 / 0.1] * 6 + [1e-1 / 0.1] * 2  # ours: h |div B| / |B| = 1e-3 or 1e-1
    st.alpha_B[:] = np.arange(n) / 10
    path = tmp_path / "snap.h5"
    write_snapshot(path, st, {"setup": "blast", "scheme": "standard"})
    d = claims.divergence_measures(path, disturbed_only=True)
    paper = 2.0 * np.array([1e-3, 1e-3, 1e-1, 1e-1])  # h_G = 2h
    assert d["fraction"] == 0.5
    assert d["divb_logmean"] == pytest.approx(np.log10(paper).mean(), rel=1e-12)
    assert d["divb_linmean"] == pytest.approx(paper.mean(), rel=1e-12)
    assert d["divb_p90"] == pytest.approx(np.percentile(np.log10(paper), 90), rel=1e-12)
    assert d["alpha_B_median"] == pytest.approx(0.55)
    assert claims.divergence_measures(path)["fraction"] == 1.0


def test_the_card_is_a_table():
    card = verdicts(paper_like())
    assert isinstance(card, pd.DataFrame)
    assert set(card["verdict"]) <= {claims.HOLDS, claims.FAILS, claims.NOT_COMPARABLE}
