"""The zoom procedure's geometry (paper sec. 4): the parent sphere, the Lagrangian masks of the
halo's surroundings, the nested levels and their particles.

The parent is the sphere of comoving radius box/2 inscribed in the periodic parent grid
(n0^3 cells of side box/n0, Mpc/h), one dark-matter particle a cell, IDs = 1 + the cell's flat
index, so the particles of the evolved parent trace back to their cells. A zoom level l refines
the level-0 cells of its mask by the cumulative factor F_l (2 and 4 for `standard`, 2 and 8 for
`high`: 8x, 64x and 512x lower masses); its region is the mask's bounding cube plus MARGIN cells
of level l-1 (solver/ics/grf.py), or the whole periodic box where that would not fit. A particle
sits at every cell centre of the finest level whose mask holds the cell: level 0 fills the
sphere outside mask 1, level l the cells of mask l outside mask l+1. Beyond ``merge_radius``
of the sphere's radius, far from the halo, level 0's cells are merged 2 x 2 x 2 into one
particle (``merged_cells``): the tidal field there needs no finer sampling, and at the ci
scale these cells were 80% of the particles and most of the updates.

The noise hierarchy is dyadic (``dyadic``): a factor of 8 after 2 is reached through a level of
4 on the same mask, which carries no particles. So every resolution of a zoom, and the
selection run, draws the same noise on the levels they share: the `high` zoom is the `standard`
one plus smaller-scale modes, except in the splice's taper (1/4 to 3/4 of the standard's finest
Nyquist wavenumber, solver/ics/grf.py), where they are partly re-drawn (benchmarks/ICS.md).
"""
import numpy as np
from scipy import ndimage

from .grf import MARGIN, Grid


class ZoomError(ValueError):
    pass


def parent_grid(n0):
    return Grid(0, 1, (0, 0, 0), (n0, n0, n0))


def cell_centres(grid, box, n0):
    """Comoving centres (Mpc/h, box-centred) of a grid's cells, as (nx, ny, nz, 3)."""
    dx = grid.dx(box, n0)
    axes = [(np.arange(lo, lo + n) + 0.5) * dx - 0.5 * box for lo, n in zip(grid.lo, grid.shape)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def sphere_mask(n0, fraction=1.0):
    """Level-0 cells whose centres lie inside the inscribed sphere (radius n0/2 cells), or
    within ``fraction`` of its radius."""
    c = (np.arange(n0) + 0.5) - 0.5 * n0
    x, y, z = np.meshgrid(c, c, c, indexing="ij", sparse=True)
    return x ** 2 + y ** 2 + z ** 2 < (fraction * 0.5 * n0) ** 2


def merged_cells(n0, fraction):
    """Level-0 cells merged 2 x 2 x 2 into one particle (solver/ics/cluster.py): the sphere's
    cells in the blocks whose centre lies beyond ``fraction`` of its radius; none for
    fraction >= 1. n0 must be even."""
    if fraction >= 1:
        return np.zeros((n0,) * 3, bool)
    c = 2.0 * np.arange(n0 // 2) + 1.0 - 0.5 * n0
    x, y, z = np.meshgrid(c, c, c, indexing="ij", sparse=True)
    far = x ** 2 + y ** 2 + z ** 2 >= (fraction * 0.5 * n0) ** 2
    return far.repeat(2, 0).repeat(2, 1).repeat(2, 2) & sphere_mask(n0)


def lagrangian_mask(ids, n0, dilate=1):
    """The level-0 cells of the parent particles ``ids``, dilated by ``dilate`` cells and with
    the enclosed holes filled."""
    mask = np.zeros(n0 ** 3, bool)
    mask[np.asarray(ids, np.int64) - 1] = True
    return with_margin(mask.reshape(n0, n0, n0), dilate)


def with_margin(mask, dilate):
    """``mask`` dilated by ``dilate`` cells (26-connected) and with the enclosed holes filled."""
    if dilate:
        mask = ndimage.binary_dilation(mask, ndimage.generate_binary_structure(3, 3),
                                       iterations=dilate)
    return ndimage.binary_fill_holes(mask)


def dyadic(masks, factors):
    """The levels (masks, cumulative factors) of refinements by ``factors``, each a power of 2
    and none below the one before, with a level for every power of 2 in between on the mask of
    the next refinement: [2, 8] becomes [2, 4, 8], levels 4 and 8 on the same mask (4 is then
    noise only); a factor equal to the one before adds no level ([2, 2] is [2])."""
    out_masks, out_factors, prev = [], [], 1
    for mask, factor in zip(masks, factors):
        if factor & (factor - 1) or factor < max(prev, 2):
            raise ZoomError(f"refinement factor {factor} is not a power of 2 of at least "
                            f"{max(prev, 2)}: the levels share one dyadic noise hierarchy")
        while prev < factor:
            prev *= 2
            out_masks.append(mask)
            out_factors.append(prev)
    return out_masks, out_factors


def zoom_grids(masks, factors, n0):
    """Grids for level 0 and one level per (mask, cumulative factor), nested (mask l+1 inside
    mask l). The masks must lie inside the parent sphere, otherwise a ZoomError. A region is
    the mask's bounding cube with MARGIN cells of the level before (it may reach beyond the
    sphere: the noise is periodic), or the whole periodic box where that would exceed it."""
    grids = [parent_grid(n0)]
    sphere = sphere_mask(n0)
    for level, (mask, factor) in enumerate(zip(masks, factors), start=1):
        if not mask.any():
            raise ZoomError(f"level {level}: the refinement mask is empty")
        prev = grids[-1].factor
        if factor % prev or factor <= prev:
            raise ZoomError(f"level {level}: factor {factor} is not a multiple > 1 of the "
                            f"previous level's {prev}")
        if level > 1 and (mask & ~masks[level - 2]).any():
            raise ZoomError(f"level {level}: its mask is not inside level {level - 1}'s")
        idx = np.argwhere(mask)
        lo0, hi0 = idx.min(axis=0), idx.max(axis=0) + 1
        side = (hi0 - lo0).max()  # a cubic region (pynbody reads cubic GRAFIC grids only)
        lo0 = lo0 - (side - (hi0 - lo0)) // 2
        hi0 = lo0 + side
        lo = lo0 * prev - MARGIN
        hi = hi0 * prev + MARGIN
        if not sphere[mask].all():
            raise ZoomError(f"level {level}: the refined region leaves the parent sphere (a "
                            f"smaller halo, or a larger parent box)")
        r = factor // prev
        if (hi - lo).max() >= n0 * prev:  # the whole box: one periodic FFT, no margin needed
            grids.append(Grid(level, factor, (0, 0, 0), (n0 * factor,) * 3))
            continue
        grids.append(Grid(level, factor, tuple(int(v) for v in lo * r),
                          tuple(int(v) for v in (hi - lo) * r)))
    return grids


def on_grid(mask0, grid):
    """A level-0 cell mask sampled on a grid's region (each cell takes its level-0 ancestor's
    value; the parent box is periodic)."""
    n0 = mask0.shape[0]
    idx = [(np.arange(lo, lo + n) // grid.factor) % n0 for lo, n in zip(grid.lo, grid.shape)]
    return mask0[np.ix_(*idx)]


def level_masks(masks, n0):
    """Level-0 masks of the cells refined to level l or finer, l = 0 (the sphere) .. L."""
    return [sphere_mask(n0), *masks]


def level_cells(grids, masks, n0):
    """Per level, a boolean array on its region: the cells that carry its particles."""
    covered = level_masks(masks, n0)
    out = []
    for g in grids:
        keep = covered[g.level]
        if g.level + 1 < len(covered):
            keep = keep & ~covered[g.level + 1]
        out.append(on_grid(keep, g))
    return out
