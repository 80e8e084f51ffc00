"""Fig. 2: Orszag-Tang vortex at t = 1.0, resistivity parameter alpha_B (top) and divergence
error eps_B = log10(h_G |div B|/|B|) in the paper's convention (h_G = 2h; bottom) of the
Standard, PM05 cleaned and TP13 cleaned schemes."""
import matplotlib.pyplot as plt

from . import save
from .mhd_maps import map_grid


def plot(maps, out):
    """maps: orszag_tang/{scheme}/maps_t1.0.h5 per scheme (column order)."""
    fig = map_grid(list(maps), ["alpha_B", "divb_error"], suptitle="Orszag-Tang vortex")
    save(fig, out)
    plt.close(fig)
