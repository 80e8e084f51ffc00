"""Validation of self-gravity: the Evrard (1988) collapse's energies against time (the standard
test of SPH with gravity), and the Zel'dovich plane wave's displacement amplitude in the expanding
sphere against linear theory D(z)/D(z_c) (log axes, as growth plots are)."""
import matplotlib.pyplot as plt
import pandas as pd

from . import log_ticks, save

CURVES = [("kinetic_energy", "kinetic"), ("thermal_energy", "thermal"),
          ("potential_energy", "potential"), ("total_energy", "total")]


def plot(evrard, zeldovich, out):
    """evrard: evrard_energy.csv; zeldovich: zeldovich_growth.csv. Returns the (closed)
    figure."""
    ev, zd = pd.read_csv(evrard), pd.read_csv(zeldovich)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    for key, label in CURVES:
        a.plot(ev["time"], ev[key], label=label)
    a.set_xlabel(r"$t$ [$(R^3/GM)^{1/2}$]")
    a.set_ylabel(r"energy [$GM^2/R$]")
    a.set_title(f"Evrard collapse, total energy within "
                f"{100 * ev['total_rel_change'].abs().max():.2f}%", fontsize=10)
    a.legend(fontsize=8)
    one = 1.0 + zd["redshift"]
    b.loglog(one, zd["linear"], "k-", lw=1, label=r"linear theory $D(z)/D(z_c)$")
    b.loglog(one, zd["amplitude"], "o", color="tab:red", label="particles (inner half)")
    b.invert_xaxis()
    log_ticks(b.xaxis, subs=(1.0, 2.0, 3.0, 5.0))  # 3, 5, 10, 20, 30, 50
    b.set_xlabel(r"$1 + z$")
    b.set_ylabel("displacement amplitude [comoving, units of 1/k]")
    b.set_title(f"Zel'dovich plane wave, largest deviation "
                f"{100 * zd['rel_error'].abs().max():.1f}%", fontsize=10)
    b.legend(fontsize=8)
    save(fig, out)
    plt.close(fig)
    return fig
