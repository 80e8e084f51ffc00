"""Fig. 4: MHD blast wave at t = 0.03, resistivity parameter alpha_B (top) and divergence error
eps_B = log10(h_G |div B|/|B|) in the paper's convention (h_G = 2h; bottom) of the Standard, PM05
cleaned and TP13 cleaned schemes."""
import matplotlib.pyplot as plt

from . import save
from .mhd_maps import map_grid


def plot(maps, out):
    """maps: blast/{scheme}/maps_t0.03.h5 per scheme (column order)."""
    fig = map_grid(list(maps), ["alpha_B", "divb_error"], suptitle="MHD blast wave")
    save(fig, out)
    plt.close(fig)
