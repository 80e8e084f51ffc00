"""Fig. A1: By(x) of the Ryu & Jones (1995) shock tube 1b at t = 0.03: the Athena++ reference
(black line), PM05 cleaned (blue circles) and TP13 cleaned (red crosses), with the L1 errors of
By against the reference of the schemes plotted (the L1 table may hold more)."""
import matplotlib.pyplot as plt
import pandas as pd

from ..analysis.mhd_tests import read_reference
from . import save

STYLE = {  # the paper's markers; other schemes get the next free colour
    "pm05_cleaned": dict(marker="o", mfc="none", color="tab:blue", ls="none", ms=4),
    "tp13_cleaned": dict(marker="x", color="tab:red", ls="none", ms=4),
}


def plot(profiles, reference, l1, out):
    """profiles: shocktube_1b/{scheme}/shocktube_1b_profile.csv per scheme; reference: the
    Athena++ shocktube_1b.h5; l1: shocktube_1b_l1.csv. Returns the (closed) figure."""
    ref, attrs = read_reference(reference)
    err = pd.read_csv(l1)
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    ax.plot(ref["x"], ref["By"], "-", color="k", lw=1, label=f"Athena++ ({len(ref['x'])} cells)",
            zorder=3)
    l1_lines = []  # the L1 errors of the schemes plotted only
    for path in profiles:
        df = pd.read_csv(path)
        scheme = df["scheme"].iloc[0]
        row = err[err["scheme"] == scheme].iloc[0]
        style = STYLE.get(scheme, dict(marker=".", ls="none", ms=3))
        ax.plot(df["x"], df["By"], label=row["label"], **style)
        l1_lines.append(f"{row['label']}: L1(By) = {row['l1_By']:.3g}")
    ax.set_xlim(-0.5, 0.5)
    ax.set_xlabel(r"$x$")
    ax.set_ylabel(r"$B_y$ (code units, $\mu_0 = 1$)")
    res = int(err["resolution"].iloc[0])
    ax.set_title(f"Shock tube 1b, $t = {float(attrs['time']):g}$, {res} particles per unit "
                 "length (dense side)", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    ax.text(0.02, 0.03, "\n".join(l1_lines), transform=ax.transAxes, fontsize=7, va="bottom")
    save(fig, out)
    plt.close(fig)
    return fig
