"""Particle and GRAFIC initial conditions of the parent sphere and of the zoomed cluster
(paper sec. 4).

A particle at comoving lattice point q (a cell centre of its level) with the spliced Zel'dovich
displacement psi(q) (solver/ics/grf.py) starts, in the solver's physical coordinates, at

    r = a (q + psi),    v = H r + a H f psi          (f = dln D/dln a at z_start),

with the mass of its cell at the mean matter density and a comoving softening proportional to
its level's spacing. Far from the halo, the parent cells of ``merged`` (solver/ics/zoom.py
``merged_cells``) are merged 2 x 2 x 2: one particle at the centre of mass of the block's
members (q and psi averaged), their summed mass and mean velocity, so mass and momentum are
kept; its softening is that of the doubled spacing. The finest level is split into dark matter
and gas, masses in the ratio (Omega_m - Omega_b) : Omega_b, offset along the cell diagonal by
half a cell in total so that the pair's centre of mass is q (both keep the node's
displacement). The gas starts at the mean baryon density, at the CMB-decoupled temperature
(Cosmology.gas_temperature) and with a uniform seed field along x of B_comoving (1 + z)^2
physical, which is divergence free.
"""
import numpy as np
from astropy import units as u
from scipy import ndimage

from ..state import Box, State
from ..units import COSMO, specific_energy
from . import grafic
from .zoom import cell_centres, level_masks, on_grid, sphere_mask


# parent cells (centre to centre) that must separate a merged cell from a refined one. Measured
# on the ci zoom (benchmarks/GRAVITY.md), the merged blocks' radial force bias on the finest
# particles: 1.1e-4 at 2.2 cells, 9.3e-5 at 2.4, 4.0e-5 at 3.2, against the 1e-4 the gravity
# solver is held to
MERGE_MARGIN = 3.0


def _to_kpc(x_mpc_h, cosmo):
    return np.asarray(x_mpc_h) * 1000.0 / cosmo.h


def _level_particles(real, level, cells):
    """Comoving lattice points and displacements (Mpc/h) of a level's particle cells."""
    g = real.grids[level]
    q = cell_centres(g, real.box, real.n0)[cells]
    psi = np.moveaxis(real.fields[level][1:], 0, -1)[cells]
    return q, psi


def _lattice_ids(real, level, cells):
    """Each cell's lowest-corner descendant on the finest level's global grid (n = n0 F_finest),
    1 + (i n + j) n + k."""
    g, finest = real.grids[level], real.grids[-1].factor
    n_fine, r = real.n0 * finest, finest // g.factor
    idx = [((lo + i) * r) % n_fine for lo, i in zip(g.lo, np.nonzero(cells))]
    return 1 + (idx[0] * n_fine + idx[1]) * n_fine + idx[2]


def _blocks(cells):
    """The 2 x 2 x 2 block (0 .. n_blocks - 1) of each cell of the level-0 ``cells`` (in C
    order, as _level_particles gives them) and each block's member count."""
    i, j, k = np.nonzero(cells)
    nb = (cells.shape[0] + 1) // 2
    _, block, count = np.unique(((i // 2) * nb + j // 2) * nb + k // 2, return_inverse=True,
                                return_counts=True)
    return block, count


def _block_means(block, count, x):
    """The mean of the rows of x (n, 3) over each block."""
    return np.stack([np.bincount(block, x[:, d]) for d in range(3)], axis=1) / count[:, None]


def make_state(real, cells, cosmo, z, gas=True, B_comoving_gauss=0.0, softening_fraction=0.025,
               hfact=1.2, gamma=5.0 / 3.0, ids=None, merged=None):
    """The particle state at redshift z: one particle a cell of ``cells`` (per level, a boolean
    array on its region), gas split off the finest level when ``gas``, the level-0 cells of
    ``merged`` (a level-0 mask of whole 2 x 2 x 2 blocks) one particle a block. IDs are a
    running number (gas first), or with ``ids == 'lattice'`` (dark matter only) each cell's
    lowest-corner descendant on the finest level's global grid (a merged block's: its lowest
    member's): so the particles of a multi-level selection run trace back to their level-0
    cells (``parent_cells``), and a single-level parent's IDs are 1 + the cell's flat index."""
    a = 1.0 / (1.0 + z)
    H, f = cosmo.hubble(z), cosmo.growth_rate(z)
    rho_m = cosmo.omega_m * cosmo.rho_crit(0.0)  # comoving mean matter density
    finest = len(real.grids) - 1
    fb = cosmo.omega_b / cosmo.omega_m if gas else 0.0
    cells = list(cells)
    if merged is not None and merged.any():
        refined = sphere_mask(real.n0) & ~cells[0]
        gap = ndimage.distance_transform_edt(~refined)[merged].min() if refined.any() else np.inf
        if gap < MERGE_MARGIN:
            raise ValueError(f"zoom key 'merge_radius': a merged parent cell lies {gap:.2f} "
                             f"cells from a refined one, closer than {MERGE_MARGIN} (a larger "
                             f"merge_radius)")
        cells[0] = cells[0] & ~merged
    parts = []  # (q, psi, mass, soft, lattice IDs) in code units, comoving
    for level, c in enumerate(cells):
        q, psi = (_to_kpc(x, cosmo) for x in _level_particles(real, level, c))
        dx = _to_kpc(real.dx(level), cosmo)
        m = rho_m * dx ** 3
        lattice = _lattice_ids(real, level, c)
        if level == finest and fb:
            off = 0.5 * dx * np.ones(3)
            parts.insert(0, (q + (1.0 - fb) * off, psi, fb * m, softening_fraction * dx, None))
            parts.append((q - fb * off, psi, (1.0 - fb) * m, softening_fraction * dx, lattice))
        else:
            parts.append((q, psi, m, softening_fraction * dx, lattice))
    if merged is not None and merged.any():
        q, psi = (_to_kpc(x, cosmo) for x in _level_particles(real, 0, merged))
        block, count = _blocks(merged)
        first = np.full(len(count), np.iinfo(np.int64).max)
        np.minimum.at(first, block, _lattice_ids(real, 0, merged))
        dx = _to_kpc(real.dx(0), cosmo)
        parts.append((_block_means(block, count, q), _block_means(block, count, psi),
                      rho_m * dx ** 3 * count, softening_fraction * 2 * dx, first))
    n = sum(len(p[0]) for p in parts)
    n_gas = len(parts[0][0]) if fb else 0
    extent = 1.5 * _to_kpc(0.5 * real.box, cosmo)  # the nominal (open) box holds the sphere
    st = State.allocate(n, Box.make(3, [-extent] * 3, [extent] * 3, periodic=False), gamma,
                        n_gas=n_gas)
    i = 0
    for q, psi, m, soft, _ in parts:
        s = slice(i, i + len(q))
        st.pos[s] = a * (q + psi)
        st.vel[s] = H * st.pos[s] + a * H * f * psi
        st.mass[s] = m
        st.soft[s] = soft
        i += len(q)
    if ids == "lattice":
        if gas:
            raise ValueError("lattice IDs are for dark-matter-only states")
        st.ids[:] = np.concatenate([p[4] for p in parts])
    else:
        st.ids[:] = 1 + np.arange(n)
    if n_gas:
        g = st.gas
        rho = cosmo.omega_b * cosmo.rho_crit(0.0) / a ** 3
        st.rho[g] = rho
        st.h[g] = hfact * (st.mass[g] / rho) ** (1.0 / 3.0)
        st.omega[g] = 1.0
        st.u[g] = specific_energy(cosmo.gas_temperature(z), gamma)
        st.B[g, 0] = COSMO.to_code(B_comoving_gauss * u.G) / a ** 2
    st.time = cosmo.time(z)
    return st


def parent_cells(ids, n0, finest):
    """The level-0 cells (1 + flat index) of particles with lattice IDs on a finest grid of
    factor ``finest`` (``make_state(..., ids='lattice')``)."""
    n_fine = n0 * finest
    i, j, k = np.unravel_index(np.asarray(ids, np.int64) - 1, (n_fine,) * 3)
    return 1 + np.ravel_multi_index((i // finest, j // finest, k // finest), (n0,) * 3)


def write_grafic(folder, real, masks, cosmo, z):
    """One GRAFIC folder a level (level_000, level_001, ...): ic_deltab, ic_velc*, ic_velb*
    (the baryons follow the dark matter: one transfer function) and ic_refmap (1 on the cells
    of this level that carry its particles or are refined further)."""
    a = 1.0 / (1.0 + z)
    vfact = a * cosmo.astropy.H(z).to_value(u.km / u.s / u.Mpc) * cosmo.growth_rate(z)
    covered = level_masks(masks, real.n0)
    for level, g in enumerate(real.grids):
        delta, *psi = real.fields[level]
        fields = {"ic_deltab": delta, "ic_refmap": on_grid(covered[level], g).astype(np.float32)}
        for axis, p in zip("xyz", psi):
            fields[f"ic_velc{axis}"] = fields[f"ic_velb{axis}"] = vfact * p / cosmo.h  # Mpc
        dx = real.dx(level) / cosmo.h
        grafic.write_level(f"{folder}/level_{level:03d}", fields, dx_mpc=dx,
                           origin_mpc=[lo * dx for lo in g.lo], astart=a,
                           omega_m=cosmo.omega_m, omega_lambda=cosmo.omega_lambda,
                           h0=100.0 * cosmo.h)
