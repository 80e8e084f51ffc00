"""Particle lattices: cubic (1, 2, 3D), the 2D hexagonal close-packed lattice (rows dy =
sqrt(3)/2 dx apart, alternate rows shifted by dx/2; Phantom/ndspmhd convention) and the 3D
close-packed (fcc) stack of such layers."""
import numpy as np


def cubic(n, lo, hi):
    """n[k] points per axis, cell-centred in [lo, hi) per axis; returns (N, 3) positions."""
    n = np.atleast_1d(n)
    axes = [lo[k] + (np.arange(n[k]) + 0.5) * (hi[k] - lo[k]) / n[k] for k in range(len(n))]
    grid = np.meshgrid(*axes, indexing="ij")
    pos = np.zeros((int(np.prod(n)), 3))
    for k, g in enumerate(grid):
        pos[:, k] = g.ravel()
    return pos


def hexagonal(nx, lo, hi):
    """2D close-packed lattice with nx particles per row filling [lo, hi) periodically."""
    lx = hi[0] - lo[0]
    ly = hi[1] - lo[1]
    dx = lx / nx
    ny = 2 * int((int(ly / (np.sqrt(3) / 2 * dx)) + 1) // 2)
    dy = ly / ny
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    pos = np.zeros((nx * ny, 3))
    pos[:, 0] = lo[0] + (i.ravel() + 0.25 + 0.5 * (j.ravel() % 2)) * dx
    pos[:, 1] = lo[1] + (j.ravel() + 1.0 / 6.0) * dy
    return pos


def close_packed(nx, nz, lo, hi):
    """3D face-centred cubic lattice: ``nz`` hexagonal layers (``hexagonal(nx, ...)`` in x, y)
    sqrt(2/3) dx apart in z, stacked ABC (layer l shifted by l mod 3 times (dx/2, dy/3), the
    centroid of a triangle of the layer below), so nz must be a multiple of 3 for periodicity
    in z. Every particle has 12 nearest neighbours at dx (exactly, where dy = sqrt(3)/2 dx)."""
    if nz % 3:
        raise ValueError(f"close_packed: nz = {nz} layers must be a multiple of 3")
    layer = hexagonal(nx, lo, hi)
    dx = (hi[0] - lo[0]) / nx
    ny = len(layer) // nx
    dy = (hi[1] - lo[1]) / ny
    dz = (hi[2] - lo[2]) / nz
    pos = np.tile(layer, (nz, 1))
    shift = np.repeat(np.arange(nz) % 3, len(layer))
    pos[:, 0] = lo[0] + (pos[:, 0] - lo[0] + shift * 0.5 * dx) % (hi[0] - lo[0])
    pos[:, 1] = lo[1] + (pos[:, 1] - lo[1] + shift * dy / 3.0) % (hi[1] - lo[1])
    pos[:, 2] = lo[2] + (np.repeat(np.arange(nz), len(layer)) + 0.5) * dz
    return pos
