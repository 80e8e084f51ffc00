"""Shock tubes: any Riemann problem, in 1D or as a 3D tube on a cubic lattice.

Equal-mass particles: spacing dx_L = 1/resolution on the denser side and dx_R = dx_L
(rho_L/rho_R)^(1/d) on the other (in 3D the cross-section holds an integer number of particles
on each side, periodic in y and z, and the x spacing takes up the rest). No smoothing of the jump
(as Phantom/ndspmhd default). Beyond x_range the lattice continues for 6 spacings plus the inflow
distance |v| t_end; those particles are a frozen boundary (no forces, fixed density), so the
tube behaves as an infinite one until the waves reach its ends.
Presets: ``sod``, Sod (1978), gamma = 1.4, (rho, P) = (1, 1) | (0.125, 0.1), t = 0.2;
``shocktube_1b``, Ryu & Jones (1995) test 1b as in the paper's Appendix (mu0 = 1 units):
gamma = 5/3, Bx = 3/sqrt(4 pi), (rho, P, By) = (1, 1, 5/sqrt(4 pi)) | (0.1, 10, 2/sqrt(4 pi)), t = 0.03.
"""
import numpy as np

from ..density import LIST_PAD
from ..params import Key, ParamError, number
from ..schemes import SCHEMES
from ..state import Box, State
from .lattice import cubic

STATE_KEYS = ("rho", "P", "vx", "vy", "vz", "By", "Bz")


def _state(v):
    return isinstance(v, dict) and set(v) <= set(STATE_KEYS) and all(
        number()(x) for x in v.values()) and v.get("rho", 1) > 0 and v.get("P", 1) > 0


KEYS = {
    "left": Key({"rho": 1.0, "P": 1.0}, f"a mapping with keys from {STATE_KEYS}, rho > 0, P > 0",
                _state),
    "right": Key({"rho": 0.125, "P": 0.1}, f"a mapping with keys from {STATE_KEYS}, rho > 0, P > 0",
                 _state),
    "Bx": Key(0.0, "a number", number()),
    "x_range": Key([-0.5, 0.5], "[x_min, x_max] with x_min < x_interface < x_max",
                   lambda v: isinstance(v, list) and len(v) == 2 and all(number()(x) for x in v)),
    "x_interface": Key(0.0, "a number inside x_range", number()),
    "tube_width": Key(12, "an integer >= 4 (3D: particles across the tube, dense side; wide "
                      "enough that the neighbour radius stays below half the width)",
                      number(4, integer=True)),
}
DEFAULTS = {"dimension": 1, "gamma": 1.4, "t_end": 0.2, "resolution": 400}
SQ4PI = float(np.sqrt(4.0 * np.pi))  # a Python float: presets are dumped to YAML
PRESETS = {
    "sod": {},
    "shocktube_1b": {"scheme": "pm05_cleaned", "gamma": 5.0 / 3.0, "t_end": 0.03,
                     "Bx": 3.0 / SQ4PI, "left": {"rho": 1.0, "P": 1.0, "By": 5.0 / SQ4PI},
                     "right": {"rho": 0.1, "P": 10.0, "By": 2.0 / SQ4PI}, "resolution": 1000},
}
BOUNDARY_LAYERS = 6


def _full(s):
    return {k: float(s.get(k, 0.0)) for k in STATE_KEYS}


def _check_width(p, contrast):
    """The minimum image sees one periodic copy of each neighbour, so the neighbour radius
    2 h LIST_PAD must stay below half the tube's width. The sparse side has the largest h,
    hfact dx_dense contrast^(1/3), so the width in dense spacings must exceed
    4 LIST_PAD hfact contrast^(1/3) (Sod: 10.6, shock tube 1b: 11.4)."""
    need = 4.0 * LIST_PAD * p["hfact"] * contrast ** (1.0 / 3.0)
    if p["tube_width"] <= need:
        raise ParamError(f"parameter 'tube_width' = {p['tube_width']} is not allowed: the sparse "
                         f"side's neighbour radius reaches half the tube; expected an integer "
                         f"> {need:.2f} (4 x {LIST_PAD} x hfact {p['hfact']} x density ratio "
                         f"{contrast:.3g}^(1/3))")


def make_state(p):
    ndim = p["dimension"]
    if ndim == 2:
        raise ParamError("parameter 'dimension' = 2 is not allowed for shocktube: expected 1 or 3")
    left, right = _full(p["left"]), _full(p["right"])
    if not SCHEMES[p["scheme"]].mhd and any([p["Bx"], left["By"], left["Bz"], right["By"],
                                            right["Bz"]]):
        raise ParamError("a magnetic field (Bx, By, Bz) needs an MHD scheme, not scheme 'hydro'")
    x0, x1 = p["x_range"]
    xi = p["x_interface"]
    if not x0 < xi < x1:
        raise ParamError(f"parameter 'x_interface' = {xi} is not allowed: expected inside "
                         f"x_range = {p['x_range']}")
    dense = max(left["rho"], right["rho"])
    dx_dense = 1.0 / p["resolution"]
    if ndim == 3:
        _check_width(p, dense / min(left["rho"], right["rho"]))
    width = p["tube_width"] * dx_dense if ndim == 3 else 1.0
    n_dense = p["tube_width"]
    pos_parts, side = [], []
    mass = None
    for s, sign, edge in ((left, -1.0, x0), (right, 1.0, x1)):
        if ndim == 1:
            dx = dx_dense * dense / s["rho"]
            ny = 1
            mass = dense * dx_dense
        else:
            ny = max(1, int(round(n_dense * (s["rho"] / dense) ** (1.0 / 3.0))))
            mass = dense * dx_dense ** 3
            dx = mass / (s["rho"] * (width / ny) ** 2)
        extra = BOUNDARY_LAYERS + int(np.ceil(abs(s["vx"]) * p["t_end"] / dx))
        nx = int(np.ceil(abs(edge - xi) / dx)) + extra
        xs = xi + sign * (np.arange(nx) + 0.5) * dx
        if ndim == 1:
            pts = np.zeros((nx, 3))
            pts[:, 0] = xs
        else:
            yz = cubic([ny, ny], [0.0, 0.0], [width, width])
            pts = np.zeros((nx * ny * ny, 3))
            pts[:, 0] = np.repeat(xs, ny * ny)
            pts[:, 1:] = np.tile(yz[:, :2], (nx, 1))
        pos_parts.append(pts)
        side.append(np.full(len(pts), sign))
    pos = np.concatenate(pos_parts)
    side = np.concatenate(side)
    box = Box.make(ndim, [x0, 0.0, 0.0], [x1, width, width], periodic=[False, True, True])
    st = State.allocate(len(pos), box, p["gamma"])
    st.pos[:] = pos
    st.mass[:] = mass
    for s, sign in ((left, -1.0), (right, 1.0)):
        sel = side == sign
        st.rho[sel] = s["rho"]
        st.u[sel] = s["P"] / ((p["gamma"] - 1.0) * s["rho"])
        st.vel[sel] = [s["vx"], s["vy"], s["vz"]]
        st.B[sel] = [p["Bx"], s["By"], s["Bz"]]
    st.h[:] = p["hfact"] * (st.mass / st.rho) ** (1.0 / ndim)
    st.omega[:] = 1.0
    st.frozen[:] = (pos[:, 0] < x0) | (pos[:, 0] > x1)
    st.alpha[:] = p["alpha_av_max"]
    return st


def left_right(p):
    """(rho, vx, P) of the two states, for the exact (hydrodynamic) solution."""
    left, right = _full(p["left"]), _full(p["right"])
    return (left["rho"], left["vx"], left["P"]), (right["rho"], right["vx"], right["P"])
