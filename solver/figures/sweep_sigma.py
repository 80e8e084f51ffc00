"""The sigma sweep: each quantity of results/{scale}/sweep/sigma_sweep.csv against the cleaning
parameter sigma (log axis, the paper's range 0.2-5), one row per setup (Orszag-Tang vortex at
t_end: mean divergence error and magnetic energy; cluster at z = 0: mean divergence error and
eps_mag inside r200, central |B|), the paper's choice sigma = 1 dashed. Each row is a subfigure
as wide as the figure, so rows with fewer quantities leave no empty panel. The sweep goes beyond
the paper, so its divergence error is ours (h Monaghan's, support 2h, as in the Phantom / Tricco
& Price literature; the paper's convention would read 0.30 higher). A quantity with no finite
value (no gas within 0.1 r200 of a poorly resolved ci halo) leaves its panel empty, with the
reason written in it."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from . import log_ticks, save

PANELS = {  # setup: [(column, label, log y)]
    "orszag_tang": [("mean_log_divb_error",
                     r"$\langle\log_{10}(h|\nabla\cdot B|/|B|)\rangle$, support $2h$",
                     False), ("magnetic_energy", r"$E_{\rm mag}$ (code units)", True)],
    "cluster": [("mean_log_divb_error",
                 r"$\langle\log_{10}(h|\nabla\cdot B|/|B|)\rangle_{r_{200}}$, support $2h$",
                 False), ("emag_erg_cm3", r"$\epsilon_{\rm mag}(<r_{200})$ [erg cm$^{-3}$]", True),
                ("central_B_gauss", r"$|B|(<0.1\,r_{200})$ [G]", True)],
}
TITLES = {"orszag_tang": "Orszag-Tang vortex, Cleaned", "cluster": "Cluster at z = 0, Cleaned"}
EMPTY = {"central_B_gauss": "no gas within 0.1 $r_{200}$\nat this resolution"}


def plot(table, out):
    """table: sweep/sigma_sweep.csv. Returns the (closed) figure."""
    df = pd.read_csv(table)
    setups = [s for s in PANELS if s in set(df["setup"])]
    ncol = max(len(PANELS[s]) for s in setups)
    fig = plt.figure(figsize=(3.6 * ncol, 3.4 * len(setups)), layout="constrained")
    rows = fig.subfigures(len(setups), 1, squeeze=False)[:, 0]
    for subfig, setup in zip(rows, setups):
        d = df[df["setup"] == setup].sort_values("sigma")
        subfig.suptitle(TITLES[setup], fontsize=10, x=0.02, ha="left")
        for col, (key, label, log) in enumerate(PANELS[setup]):
            ax = subfig.add_subplot(1, len(PANELS[setup]), col + 1)
            ax.plot(d["sigma"], d[key], "o-", color="tab:green")
            ax.axvline(1.0, color="0.4", ls="--", lw=0.8, label=r"$\sigma = 1$ (paper)")
            ax.set_xscale("log")
            log_ticks(ax.xaxis)  # 0.2, 0.5, 1, 2, 5
            shown = d[key].to_numpy(float)
            if not (np.isfinite(shown) & ((shown > 0) | (not log))).any():  # say why it is empty
                ax.text(0.5, 0.5, EMPTY.get(key, "no finite value"), transform=ax.transAxes,
                        ha="center", va="center", fontsize=8)
            elif log:
                ax.set_yscale("log")
            ax.set_xlabel(r"cleaning parameter $\sigma$")
            ax.set_ylabel(label)
            if col == 0:
                ax.legend(fontsize=8)
    save(fig, out)
    plt.close(fig)
    return fig
