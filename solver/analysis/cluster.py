"""Tables of the cluster runs (the paper's sec. 4) from their snapshots, in physical units.

* ``history_table``: the most massive progenitor from z = 0 back to z = 3 (Fig. 8): its M200
  (about 200 rho_crit(z)), the mean magnetic energy density inside r200,
  eps_mag = sum_j (B_j^2 / 8 pi) (m_j / rho_j) / (4 pi r200^3 / 3) in erg/cm^3, and the mean
  divergence error <log10(h |div B| / |B|)> (eq. 8) of the gas inside r200. The progenitor at
  each earlier output is found by shrinking spheres started from the centre of mass of the
  particles that were inside r200 at the later one (particle IDs); an output where no
  progenitor of at least SO_MIN_PARTICLES is overdense is a row of NaN.
* ``profiles_table``: radial profiles at z = 0 in logarithmic shells from 0.02 to 3 r200
  (Figs 7 and 10): the volume-weighted mean |B| (gauss), the mean alpha_B, the applied
  resistivity eta (cm^2/s: the constant eta of ``constant``, else the eta the artificial
  resistivity applies, pair by pair as the force takes it, about alpha_B v_sig,B |r_ij|/2 with
  the pair's signal speed, averaged per particle: mhd.applied_resistivity; no smoothing-length
  convention enters) and the mean divergence error.
* ``emission_table``: synthetic X-ray and 1.4 GHz radio maps in the xy, xz and yz planes and
  the I_R - I_X fits (Fig. 11; ``emission.py``), about the same centre.
* ``slices_table``: the xy slice through the halo centre (Figs 5, 6, 9), rendered from the gas
  with the SPH kernel (``render.py``): density (Msun/kpc^3), |B| (gauss) and the divergence
  error (the log of the normalised map of h |div B| / |B|).

Centres are shrinking-sphere centres (Power et al. 2003): at z = 0 of the finest dark matter
(the zoomed halo), earlier of all particles about the progenitor's particles.
"""
import dataclasses
import json
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
from astropy import units as u

from .. import io, mhd
from ..cosmology import Cosmology
from ..density import LIST_PAD, density_pass
from ..params import COMMON
from ..schemes import SCHEMES
from ..tree import Tree
from ..units import COSMO
from . import emission, halos
from .mhd_tests import divb_ratio
from .render import pixel_centres, render

Z_HISTORY = 3.0  # the paper's Fig. 8 starts at z = 3
PROFILE_RANGE = (0.02, 3.0)  # in r200
PROFILE_BINS = 24
GAUSS = COSMO.magnetic_field_gauss
PRESSURE_CGS = COSMO.pressure_cgs  # erg/cm^3 per code pressure unit
DIFFUSIVITY_CGS = float((1.0 * u.kpc * u.km / u.s).to_value(u.cm ** 2 / u.s))


def read_run_snapshot(path):
    """(state, redshift, params, cosmology) of a cosmological snapshot."""
    state, params = io.read_snapshot(path)
    z = _snapshot_redshift(path)
    return state, z, params, Cosmology(**params["cosmology"])


def finest_dm(state):
    dm = slice(state.n_gas, state.n)
    return np.flatnonzero(np.isclose(state.mass[dm], state.mass[dm].min(), rtol=1e-6)) + \
        state.n_gas


def halo(state, z, cosmo, start=None, radius=None):
    """Shrinking-sphere centre, r200 and M200 (code units) of the halo about ``start`` (all
    particles within ``radius``), or by default of the zoomed halo: the shrinking-sphere centre
    of the finest dark matter (the coarser levels can hold more massive haloes far away)."""
    if start is None:
        fine = finest_dm(state)
        centre = halos.shrinking_sphere_centre(state.pos[fine], state.mass[fine])
    else:
        centre = halos.shrinking_sphere_centre(state.pos, state.mass, start=start,
                                               radius=radius)
    r200, m200 = halos.spherical_overdensity(state.pos, state.mass, centre, cosmo.rho_crit(z))
    return centre, r200, m200


def gas_inside(state, centre, radius):
    g = state.gas
    d = np.linalg.norm(state.pos[g] - centre, axis=1)
    return np.flatnonzero(d < radius)


def mean_log_divb_error(state, idx):
    ratio = divb_ratio(state.h[idx], state.divB[idx], state.B[idx])
    ratio = ratio[ratio > 0]
    return float(np.log10(ratio).mean()) if ratio.size else float("nan")


def magnetic_energy_density(state, idx, radius):
    """Mean B^2/8pi (erg/cm^3) inside a sphere: the gas's magnetic energy over its volume."""
    e = 0.5 * np.sum(state.B[idx] ** 2, axis=1) * state.mass[idx] / state.rho[idx]
    return float(e.sum() / (4.0 / 3.0 * np.pi * radius ** 3) * PRESSURE_CGS)


def _snapshot_redshift(path):
    with h5py.File(path, "r") as f:
        return float(f["Header"].attrs["Redshift"])


def history_table(final, snapshots):
    """The most massive progenitor from z = 0 back to Z_HISTORY (module docstring)."""
    paths = sorted(Path(snapshots).glob("snap_*.h5"), key=_snapshot_redshift)
    paths = [p for p in paths if _snapshot_redshift(p) <= Z_HISTORY + 1e-9]
    if not paths or _snapshot_redshift(paths[0]) > 1e-9:
        paths = [Path(final), *paths]
    rows, members = [], None
    for path in paths:
        state, z, params, cosmo = read_run_snapshot(path)
        row = {"redshift": z, "log1pz": np.log10(1.0 + z), "scheme": params["scheme"]}
        try:
            if members is None:
                centre, r200, m200 = halo(state, z, cosmo)
            else:
                sel = np.isin(state.ids, members)
                start = np.average(state.pos[sel], axis=0, weights=state.mass[sel])
                spread = np.sqrt(np.average(np.sum((state.pos[sel] - start) ** 2, axis=1),
                                            weights=state.mass[sel]))
                centre, r200, m200 = halo(state, z, cosmo, start=start, radius=2.0 * spread)
        except ValueError:  # no overdense progenitor resolved: a gap, the tracing goes on
            rows.append(row)
            continue
        d = np.linalg.norm(state.pos - centre, axis=1)
        members = state.ids[d < r200]
        gas = gas_inside(state, centre, r200)
        rows.append({**row, "m200_msun": m200 * 1e10, "r200_kpc": r200,
                     "emag_erg_cm3": magnetic_energy_density(state, gas, r200),
                     "mean_log_divb_error": mean_log_divb_error(state, gas),
                     "n_gas_r200": len(gas), "centre_x_kpc": centre[0],
                     "centre_y_kpc": centre[1], "centre_z_kpc": centre[2]})
    return pd.DataFrame(rows).sort_values("redshift", ascending=False, ignore_index=True)


def applied_resistivity(state, params, idx):
    """eta (cm^2/s) applied to the gas particles idx (module docstring)."""
    scheme = SCHEMES[params["scheme"]]
    if scheme.resistivity == "constant":
        return np.full(len(idx), params["eta"] * DIFFUSIVITY_CGS)
    if scheme.resistivity == "none":
        return np.zeros(len(idx))
    return artificial_eta(state, params)[idx] * DIFFUSIVITY_CGS


def artificial_eta(state, params):
    """mhd.applied_resistivity of every gas particle (code units), on the pairs the force
    loop takes: the snapshot's gas in tree order on a copy of the state, whose density pass
    gives the lists and Omega (snapshots do not store it)."""
    st = dataclasses.replace(state, arrays=dict(state.arrays))  # reorder() replaces arrays
    box, n_gas = st.box, st.n_gas
    tree = Tree(box.ndim, box.lo, box.size, box.periodic)
    radius = 2.0 * LIST_PAD * st.h[:n_gas]
    order = tree.build(st.pos[:n_gas], radius)
    st.reorder(order)
    radius = radius[order]
    tree.refit(st.pos[:n_gas], radius)
    targets = np.arange(n_gas)
    hfact, tol = (params.get(k, COMMON[k].default) for k in ("hfact", "h_tolerance"))
    lists = density_pass(tree, st, targets, radius, hfact, tol)
    eta = np.empty(n_gas)
    eta[order] = mhd.applied_resistivity(targets, *lists, st.pos, st.vel, st.mass, st.h,
                                         st.rho, st.omega, st.u, st.B, st.alpha_B, st.gamma,
                                         box.size, box.periodic, box.ndim)
    return eta


def profiles_table(final):
    """Radial profiles at z = 0 (module docstring); r in kpc and in r200."""
    state, z, params, cosmo = read_run_snapshot(final)
    centre, r200, m200 = halo(state, z, cosmo)
    g = np.arange(state.n_gas)
    r = np.linalg.norm(state.pos[g] - centre, axis=1)
    edges = np.geomspace(*PROFILE_RANGE, PROFILE_BINS + 1) * r200
    vol = state.mass[g] / state.rho[g]
    bmag = np.linalg.norm(state.B[g], axis=1) * GAUSS
    eta = applied_resistivity(state, params, g)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        s = np.flatnonzero((r >= lo) & (r < hi))
        row = {"r_kpc": np.sqrt(lo * hi), "r_lo_kpc": lo, "r_hi_kpc": hi,
               "r_over_r200": np.sqrt(lo * hi) / r200, "n_gas": len(s),
               "B_gauss": np.nan, "alpha_B": np.nan, "eta_cm2_s": np.nan,
               "mean_log_divb_error": np.nan}
        if len(s):
            row.update({"B_gauss": float(np.average(bmag[s], weights=vol[s])),
                        "alpha_B": float(state.alpha_B[s].mean()),
                        "eta_cm2_s": float(eta[s].mean()),
                        "mean_log_divb_error": mean_log_divb_error(state, g[s])})
        rows.append(row)
    df = pd.DataFrame(rows)
    df["scheme"] = params["scheme"]
    df["r200_kpc"] = r200
    df["m200_msun"] = m200 * 1e10
    return df


def slices_table(final, pixels, width_kpc):
    """The xy slice through the halo centre, width_kpc across (module docstring)."""
    state, z, params, cosmo = read_run_snapshot(final)
    centre, r200, m200 = halo(state, z, cosmo)
    g = state.gas
    half = 0.5 * width_kpc
    extent = (centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half)
    shape = (int(pixels), int(pixels))
    pos, h, m, rho, B = state.pos[g], state.h[g], state.mass[g], state.rho[g], state.B[g]
    opts = dict(extent=extent, shape=shape, ndim=3, z0=centre[2])
    dens = render(pos, h, m, rho, rho, **opts)
    norm = render(pos, h, m, rho, {"B": np.linalg.norm(B, axis=1) * GAUSS,
                                   "divb_ratio": divb_ratio(h, state.divB[g], B)},
                  normalise=True, **opts)
    with np.errstate(divide="ignore", invalid="ignore"):
        divb_error = np.log10(norm["divb_ratio"])
    x, y = pixel_centres(extent, shape)
    return {
        "arrays": {"rho_msun_kpc3": dens * 1e10, "B_gauss": norm["B"], "divb_error": divb_error,
                   "x_kpc": x - centre[0], "y_kpc": y - centre[1]},
        "attrs": {"extent": np.array([-half, half, -half, half]), "redshift": z,
                  "scheme": params["scheme"], "label": SCHEMES[params["scheme"]].label,
                  "centre_kpc": centre, "r200_kpc": r200, "m200_msun": m200 * 1e10,
                  "n_gas": int(state.n_gas)},
    }


def emission_table(final, pixels, width_kpc):
    """(maps, fits): the X-ray and radio maps with their metadata (a ``write_maps`` table) and
    the fits of eq. 17 (emission.emission_tables) about the halo's centre."""
    state, z, params, cosmo = read_run_snapshot(final)
    centre = halo(state, z, cosmo)[0]
    res = emission.emission_tables(final, centre_kpc=centre, pixels=pixels, width_kpc=width_kpc)
    attrs = {k: (json.dumps(v) if isinstance(v, dict) else v) for k, v in res.meta.items()}
    attrs.update({"scheme": params["scheme"], "label": SCHEMES[params["scheme"]].label})
    return {"arrays": res.maps, "attrs": attrs}, res.fits
