"""The zoom procedure end to end (paper sec. 4), one function a workflow stage:

1. ``parent``: the dark-matter-only selection run's ICs at z_start: the parent sphere, refined
   by ``select_factors`` within ``select_radii`` of its radius (the same noise as the zooms', so
   the same universe, resolving the target with hundreds of particles; the parent cells
   beyond ``merge_radius`` merged 2 x 2 x 2, as in the zooms), and its GRAFIC levels;
2. (the run to z = 0: ``python -m solver run`` with setup ``cosmological_ics``);
3. ``candidates``: the ``candidates`` halos whose M200 is nearest the target, each with the
   Lagrangian masks of the parent cells of its particles within each refinement radius
   (``refine_r200``, the paper's 8 and 4 r200);
4. ``zoom_ics``: the refined ICs of a resolution (its cumulative refinement factors), gas in the
   finest level, and their GRAFIC levels;
5. ``verdict``: a candidate's DM-only zoom at z = 0 qualifies when its M200 is within
   ``m200_tolerance`` of the target with no low-resolution particle inside ``clean_r200`` r200
   (the paper: "free of contamination to about 3 r200"); ``choose`` takes the first that does;
6. ``contamination``: the low-resolution mass fraction about the halo of an evolved zoom.

A zoom configuration (the ``zoom`` entry of config/scales/{scale}.yaml) has the keys of
ZOOM_KEYS; ``check`` validates one before any job runs.
"""
import dataclasses
import json

import numpy as np
import pandas as pd

from .. import io
from ..analysis import cluster as cluster_analysis
from ..analysis import halos
from ..cosmology import Cosmology
from ..units import COSMO
from . import cluster, zoom
from .grf import realise

ZOOM_KEYS = {
    "box_mpc_h": "the parent box side (comoving Mpc/h); the parent sphere is inscribed",
    "n_parent": "parent grid cells per side",
    "seed": "white-noise seed",
    "z_start": "redshift of the ICs",
    "target_m200_msun": "M200 (Msun) of the halo to zoom on",
    "refine_r200": "radii (in r200, decreasing) whose Lagrangian regions are refined",
    "factors": "per resolution, the cumulative refinement factor of each radius",
    "search_radius": "fraction of the sphere's radius within which the halo is searched",
    "softening_fraction": "comoving softening / the level's spacing",
    "B_comoving_gauss": "comoving seed field along x (gauss)",
    "select_factors": "cumulative refinement factors (powers of 2) of the selection run",
    "select_radii": "the fraction of the sphere's radius refined by each select factor",
    "candidates": "how many halos nearest the target to try, each by its DM-only zoom",
    "m200_tolerance": "a zoom's z = 0 M200 must lie within this fraction of the target",
    "clean_r200": "no low-resolution particle may lie within this many r200 of the zoom's halo",
    "mask_dilation": "parent cells by which the Lagrangian masks are dilated (the margin)",
    "merge_radius": "fraction of the sphere's radius beyond which the parent cells are merged "
                    "2 x 2 x 2 into one particle (1: none)",
}
LINKING_LENGTH = 0.2  # friends-of-friends, in mean interparticle spacings (Davis et al. 1985)
MIN_MEMBERS = 20


def check(cfg, cosmo=None):
    """Raise ValueError naming the key when a zoom configuration cannot work: the target must be
    resolved by the selection run (>= MIN_MEMBERS of its finest particles), the outermost refined
    region must fit inside the parent sphere, factors must be powers of 2 (zoom.dyadic)."""
    cosmo = cosmo or Cosmology()
    missing = sorted(set(ZOOM_KEYS) - set(cfg))
    if missing:
        raise ValueError(f"zoom: missing keys {missing}; the keys are {ZOOM_KEYS}")
    box, n0 = cfg["box_mpc_h"], cfg["n_parent"]
    rho_m = cosmo.omega_m * cosmo.rho_crit(0.0)  # code units (1e10 Msun / kpc^3)
    dx = box / n0 * 1000.0 / cosmo.h  # kpc
    m_parent = rho_m * dx ** 3 * 1e10
    target = cfg["target_m200_msun"]
    sel_f, sel_r = list(cfg["select_factors"]), list(cfg["select_radii"])
    if len(sel_f) != len(sel_r) or sorted(sel_r, reverse=True) != sel_r or \
            any(not 0 < r <= 1 for r in sel_r):
        raise ValueError(f"zoom keys 'select_radii' = {sel_r} is not allowed: one fraction in "
                         f"(0, 1] per select factor ({sel_f}), decreasing")
    if sel_r and cfg["search_radius"] > sel_r[-1]:
        raise ValueError(f"zoom key 'search_radius' = {cfg['search_radius']} is not allowed: "
                         f"halos are searched where the selection run is finest, within "
                         f"select_radii[-1] = {sel_r[-1]}")
    try:
        zoom.dyadic(sel_r, sel_f)
    except zoom.ZoomError as err:
        raise ValueError(f"zoom key 'select_factors' = {sel_f} is not allowed: {err}") from None
    m_select = m_parent / (sel_f[-1] if sel_f else 1) ** 3
    if target < MIN_MEMBERS * m_select:
        raise ValueError(
            f"zoom key 'target_m200_msun' = {target:.3g} is not allowed: the selection run's "
            f"finest particles have {m_select:.3g} Msun, so its halos start at {MIN_MEMBERS} x "
            f"that = {MIN_MEMBERS * m_select:.3g} Msun (raise n_parent, select_factors or the "
            f"target)")
    for key, lo, hi in (("m200_tolerance", 0, 1), ("clean_r200", 0, 20)):
        if not lo < cfg[key] <= hi:
            raise ValueError(f"zoom key '{key}' = {cfg[key]} is not allowed: in ({lo}, {hi}]")
    if not (isinstance(cfg["mask_dilation"], int) and cfg["mask_dilation"] >= 0):
        raise ValueError(f"zoom key 'mask_dilation' = {cfg['mask_dilation']} is not allowed: an "
                         f"integer >= 0")
    if not (isinstance(cfg["candidates"], int) and cfg["candidates"] >= 1):
        raise ValueError(f"zoom key 'candidates' = {cfg['candidates']} is not allowed: an "
                         f"integer >= 1")
    radii = cfg["refine_r200"]
    if sorted(radii, reverse=True) != list(radii) or min(radii) <= 0:
        raise ValueError(f"zoom key 'refine_r200' = {radii} is not allowed: positive, decreasing")
    for res, factors in cfg["factors"].items():
        if len(factors) != len(radii) or any(b & (b - 1) or b < max(a, 2) for a, b in
                                             zip([1, *factors], factors)):
            raise ValueError(f"zoom key 'factors.{res}' = {factors} is not allowed: one power "
                             f"of 2 per refine_r200 radius, none below the one before (one "
                             f"dyadic noise hierarchy, so that every resolution zooms the same "
                             f"halo)")
    r200 = (3 * target / 1e10 / (4 * np.pi * 200 * cosmo.rho_crit(0.0))) ** (1 / 3)  # kpc
    # the outermost region's mass: M200 plus the mean matter inside radii[0] r200 (a lower bound)
    m_l = target / 1e10 + rho_m * 4 / 3 * np.pi * (radii[0] * r200) ** 3
    r_l = (3 * m_l / (4 * np.pi * rho_m)) ** (1 / 3)  # Lagrangian radius, comoving kpc
    radius = 0.5 * box * 1000.0 / cosmo.h
    reach = cfg["search_radius"] * radius + r_l
    if reach > radius:
        raise ValueError(
            f"zoom key 'refine_r200' = {radii}: the Lagrangian region within {radii[0]} r200 of "
            f"a {target:.3g} Msun halo has radius >= {r_l / 1000:.1f} Mpc, which with the search "
            f"radius ({cfg['search_radius']} of the sphere) reaches {reach / radius:.2f} of the "
            f"parent sphere's radius {radius / 1000:.1f} Mpc: the refined region must lie inside "
            f"(a larger box_mpc_h or a smaller search_radius)")
    merge = cfg["merge_radius"]
    if not (0 < merge <= 1 and (merge == 1 or n0 % 2 == 0)):
        raise ValueError(f"zoom key 'merge_radius' = {merge} is not allowed: in (0, 1], below 1 "
                         f"only for an even n_parent (2 x 2 x 2 blocks of its cells)")
    inner = max([reach / radius, *sel_r])
    if merge < 1 and merge < inner:
        raise ValueError(f"zoom key 'merge_radius' = {merge} is not allowed: the refined regions "
                         f"(the selection run's, and the zoom's within the search radius) reach "
                         f"{inner:.2f} of the sphere's radius, and only unrefined cells beyond "
                         f"them can be merged")


def selection_levels(cfg):
    """The selection run's (masks, factors): concentric spheres, dyadic (zoom.dyadic)."""
    n0 = cfg["n_parent"]
    spheres = [zoom.sphere_mask(n0, r) for r in cfg["select_radii"]]
    return zoom.dyadic(spheres, cfg["select_factors"])


def parent(cfg, cosmo):
    """The selection run's ICs: its realisation, masks, cells and particle state (lattice IDs,
    cluster.make_state)."""
    n0 = cfg["n_parent"]
    masks, factors = selection_levels(cfg)
    grids = zoom.zoom_grids(masks, factors, n0)
    real = realise(cfg["seed"], cfg["box_mpc_h"], n0, grids, cosmo, cfg["z_start"])
    cells = zoom.level_cells(grids, masks, n0)
    state = cluster.make_state(real, cells, cosmo, cfg["z_start"], gas=False,
                               softening_fraction=cfg["softening_fraction"], ids="lattice",
                               merged=zoom.merged_cells(n0, cfg["merge_radius"]))
    return real, masks, state


def write_ics(path, state, cosmo, z, cfg):
    """A particle-IC snapshot (contracts.md) with the zoom configuration as its parameters."""
    io.write_snapshot(path, state, {"gravity": True, "ics": json.dumps(cfg, sort_keys=True),
                                    "cosmology": dataclasses.asdict(cosmo)},
                      units=COSMO.snapshot_attrs, header=cosmo.snapshot_attrs(z))


def candidates(final_path, cfg, cosmo):
    """The ``candidates`` halos of the evolved selection run nearest the target M200 (in log):
    per candidate a dict (redshift, centre_kpc, r200_kpc, m200_msun, n200: particles within
    r200, mask_cells) and its level-0 masks of the parent cells of the particles within each
    ``refine_r200`` radius (dilated by ``mask_dilation`` cells, holes filled)."""
    state, z, _, _ = cluster_analysis.read_run_snapshot(final_path)
    a = 1.0 / (1.0 + z)
    n0 = cfg["n_parent"]
    finest = cfg["select_factors"][-1] if cfg["select_factors"] else 1
    spacing = a * cfg["box_mpc_h"] / (n0 * finest) * 1000.0 / cosmo.h
    radius = a * 0.5 * cfg["box_mpc_h"] * 1000.0 / cosmo.h
    found = halos.find_halo(state.pos, state.mass, cosmo.rho_crit(z),
                            cfg["target_m200_msun"] / 1e10, LINKING_LENGTH * spacing,
                            region_centre=np.zeros(3),
                            region_radius=cfg["search_radius"] * radius,
                            min_members=MIN_MEMBERS)
    cells = cluster.parent_cells(state.ids, n0, finest)
    out = []
    for halo in found["ranked"][:cfg["candidates"]]:
        d = np.linalg.norm(state.pos - halo["centre"], axis=1)
        masks = [zoom.lagrangian_mask(cells[d < k * halo["r200"]], n0, cfg["mask_dilation"])
                 for k in cfg["refine_r200"]]
        info = {"redshift": z, "centre_kpc": [float(c) for c in halo["centre"]],
                "r200_kpc": float(halo["r200"]), "m200_msun": float(halo["m200"]) * 1e10,
                "n200": halo["n200"], "target_m200_msun": cfg["target_m200_msun"],
                "refine_r200": list(cfg["refine_r200"]),
                "mask_cells": [int(m.sum()) for m in masks]}
        out.append((info, masks))
    return out


def verdict(final_path, cfg, cosmo):
    """Whether an evolved DM-only zoom holds the target: its halo's z = 0 M200 within
    ``m200_tolerance`` of ``target_m200_msun`` and no low-resolution particle within
    ``clean_r200`` r200 (``contamination``). A dict: m200_msun, r200_kpc, centre_kpc,
    n_low_res (inside clean_r200 r200), qualifies, reason."""
    state, z, _, _ = cluster_analysis.read_run_snapshot(final_path)
    centre, r200, m200 = cluster_analysis.halo(state, z, cosmo)
    dm = slice(state.n_gas, state.n)
    mass = state.mass[dm]
    coarse = ~np.isclose(mass, mass.min(), rtol=1e-6)
    d = np.linalg.norm(state.pos[dm] - centre, axis=1)
    n_low = int((coarse & (d < cfg["clean_r200"] * r200)).sum())
    target, tol = cfg["target_m200_msun"], cfg["m200_tolerance"]
    off = m200 * 1e10 / target - 1.0
    reasons = []
    if abs(off) > tol:
        reasons.append(f"M200 = {m200 * 1e10:.3g} Msun is {off:+.1%} from the target "
                       f"{target:.3g} (allowed {tol:.0%})")
    if n_low:
        reasons.append(f"{n_low} low-resolution particles within {cfg['clean_r200']} r200")
    return {"m200_msun": m200 * 1e10, "r200_kpc": r200, "centre_kpc": [float(c) for c in centre],
            "n_low_res": n_low, "qualifies": not reasons, "reason": "; ".join(reasons)}


def choose(verdicts, n_candidates):
    """The index of the first qualifying verdict (``verdict``), None while fewer than
    ``n_candidates`` have been tried and none qualifies; a ValueError listing every candidate
    when all ``n_candidates`` fail."""
    for k, v in enumerate(verdicts):
        if v["qualifies"]:
            return k
    if len(verdicts) < n_candidates:
        return None
    tried = "; ".join(f"candidate {k}: {v['reason']}" for k, v in enumerate(verdicts))
    raise ValueError(f"zoom: none of the {len(verdicts)} candidate halos qualifies ({tried}); "
                     f"raise 'candidates', widen 'm200_tolerance' or change the target")


def zoom_ics(cfg, masks, factors, cosmo, gas=True):
    """The refined realisation, its level masks (zoom.dyadic) and the particle state of one
    resolution."""
    n0 = cfg["n_parent"]
    masks, factors = zoom.dyadic(masks, factors)
    grids = zoom.zoom_grids(masks, factors, n0)
    real = realise(cfg["seed"], cfg["box_mpc_h"], n0, grids, cosmo, cfg["z_start"])
    cells = zoom.level_cells(grids, masks, n0)
    state = cluster.make_state(real, cells, cosmo, cfg["z_start"], gas=gas,
                               B_comoving_gauss=cfg["B_comoving_gauss"],
                               softening_fraction=cfg["softening_fraction"],
                               merged=zoom.merged_cells(n0, cfg["merge_radius"]))
    return real, masks, state


def contamination(final_path, cosmo, radii=(1, 2, 3, 4, 5)):
    """Mass fractions of the coarser-than-finest dark matter within each radius (in r200) of
    the halo of an evolved zoom (solver/analysis/cluster.halo: about the finest particles)."""
    state, z, _, _ = cluster_analysis.read_run_snapshot(final_path)
    centre, r200, m200 = cluster_analysis.halo(state, z, cosmo)
    dm = slice(state.n_gas, state.n)
    pos, mass = state.pos[dm], state.mass[dm]
    fine = np.isclose(mass, mass.min(), rtol=1e-6)
    d = np.linalg.norm(pos - centre, axis=1)
    rows = []
    for k in radii:
        inside = d < k * r200
        rows.append({"radius_r200": k, "radius_kpc": k * r200,
                     "low_res_mass_fraction": float(mass[inside & ~fine].sum() /
                                                    max(mass[inside].sum(), 1e-300)),
                     "n_low_res": int((inside & ~fine).sum()),
                     "m200_msun": m200 * 1e10, "r200_kpc": r200})
    return pd.DataFrame(rows)
