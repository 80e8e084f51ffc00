"""Orszag-Tang vortex (the paper's sec. 3.1; Orszag & Tang 1979) on the periodic unit square
[0, 1]^2 (the Athena++ reference's domain): gamma = 5/3, B0 = 1/sqrt(4 pi), P = gamma B0^2 =
5/(12 pi), rho = gamma P = 25/(36 pi), v = (-sin 2 pi y, sin 2 pi x, 0),
B = B0 (-sin 2 pi y, sin 4 pi x, 0).

``dimension`` 2 (the paper's Figs 1-2): the hexagonal close-packed lattice of ``resolution``
particles per row, with the exact sqrt(3)/2 row spacing rounded to an even number of rows (1182
for 1024 per row, where the paper quotes 1024 x 1180).
``dimension`` 3: the same vortex in a slab, periodic in z, of ``layers`` close-packed layers
(lattice.close_packed; Phantom's ``orstang`` slab is 24 layers at 64 across). The slab is
``layers`` sqrt(2/3)/resolution thick, a fixed number of smoothing lengths (24 layers are 9.2
kernel supports 2h at hfact 1.2), so every resolution sees the same 2D flow with the same
number of neighbours as a 3D problem: the like-for-like problem for timing a 3D SPMHD step."""
import numpy as np

from ..params import Key, ParamError, number
from ..state import Box, State
from .lattice import close_packed, hexagonal

KEYS = {
    "layers": Key(24, "a whole multiple of 3 >= 12 (close-packed layers of the 3D slab; with "
                  "fewer, a kernel 2h reaches half the slab)",
                  lambda v: number(12, integer=True)(v) and int(v) % 3 == 0),
}
DEFAULTS = {"dimension": 2, "gamma": 5.0 / 3.0, "t_end": 1.0, "output_times": [0.5, 1.0],
            "resolution": 128, "scheme": "standard"}


def make_state(p):
    ndim, n = p["dimension"], p["resolution"]
    if ndim == 2:
        box = Box.make(2, [0.0, 0.0], [1.0, 1.0], periodic=True)
        pos = hexagonal(n, [0.0, 0.0], [1.0, 1.0])
        volume = 1.0
    elif ndim == 3:
        thickness = int(p["layers"]) * np.sqrt(2.0 / 3.0) / n
        box = Box.make(3, [0.0, 0.0, 0.0], [1.0, 1.0, thickness], periodic=True)
        pos = close_packed(n, int(p["layers"]), [0.0, 0.0, 0.0], [1.0, 1.0, thickness])
        volume = thickness
    else:
        raise ParamError(f"parameter 'dimension' = {ndim} is not allowed for orszag_tang: "
                         "expected 2 or 3")
    st = State.allocate(len(pos), box, p["gamma"])
    b0 = 1.0 / np.sqrt(4.0 * np.pi)
    pressure = p["gamma"] * b0 ** 2
    rho = p["gamma"] * pressure
    x, y = pos[:, 0], pos[:, 1]
    st.pos[:] = pos
    st.mass[:] = rho * volume / len(pos)
    st.rho[:] = rho
    st.h[:] = p["hfact"] * (st.mass / rho) ** (1.0 / ndim)
    st.omega[:] = 1.0
    st.u[:] = pressure / ((p["gamma"] - 1.0) * rho)
    st.vel[:, 0] = -np.sin(2 * np.pi * y)
    st.vel[:, 1] = np.sin(2 * np.pi * x)
    st.B[:, 0] = -b0 * np.sin(2 * np.pi * y)
    st.B[:, 1] = b0 * np.sin(4 * np.pi * x)
    st.alpha[:] = p["alpha_av_max"]
    return st
