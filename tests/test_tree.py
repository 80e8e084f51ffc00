"""Neighbour search against brute force: periodic boxes in 1/2/3D and an open clustered domain
with a density contrast above 10^6 (the cosmological case); refit after particles move."""
import numpy as np
import pytest

from solver.tree import Tree


def brute(pos, radius, i, size, periodic):
    dx = pos - pos[i]
    for k in range(3):
        if periodic[k]:
            dx[:, k] -= size[k] * np.round(dx[:, k] / size[k])
    r = np.sqrt((dx ** 2).sum(1))
    found = set(np.flatnonzero(r < np.maximum(radius[i], radius)))
    return found - {i}


def check(pos, radius, tree, sample):
    order = tree.build(pos, radius)
    pos, radius = pos[order], radius[order]
    tree.refit(pos, radius)
    off, cnt, lst = tree.neighbours(sample, pos, radius)
    for t, i in enumerate(sample):
        assert set(lst[off[t]:off[t] + cnt[t]]) == brute(pos, radius, i, tree.box_size,
                                                          tree.periodic)
    return pos, radius


@pytest.mark.parametrize("ndim", [1, 2, 3])
def test_periodic(ndim):
    rng = np.random.default_rng(ndim)
    n = 5000
    pos = np.zeros((n, 3))
    pos[:, :ndim] = rng.random((n, ndim)) * 2.0 - 1.0
    radius = rng.uniform(0.02, 0.2, n) * (1.0 / n) ** (1 / ndim) * 20
    tree = Tree(ndim, [-1, -1, -1], [2, 2, 2], [k < ndim for k in range(3)])
    check(pos, radius, tree, np.arange(0, n, 17))


def test_open_clustered_density_contrast():
    """A Plummer sphere of scale 1e-3 (a tight core inside a diffuse halo): number densities
    (particles per volume) span more than 10^6; radii scale with the local spacing."""
    rng = np.random.default_rng(7)
    n = 20000
    r = 1e-3 * (rng.random(n) ** (-2.0 / 3.0) - 1.0) ** -0.5  # Plummer radii, scale 1e-3
    d = rng.normal(size=(n, 3))
    pos = r[:, None] * d / np.linalg.norm(d, axis=1)[:, None]
    radius = 0.3 * np.maximum(r, 2e-4) * (1.0 / n) ** (1 / 3) * 10
    density = (n / (4 * np.pi / 3 * np.maximum(r, 1e-6) ** 3))
    assert density.max() / density.min() > 1e6
    tree = Tree(3, [0, 0, 0], [1, 1, 1], [False] * 3)
    sample = np.concatenate([np.arange(0, n, 97), np.argsort(r)[:50]])
    check(pos, radius, tree, sample)


def test_refit_after_drift():
    rng = np.random.default_rng(11)
    n = 4000
    pos = rng.random((n, 3))
    radius = np.full(n, 0.08)
    tree = Tree(3, [0, 0, 0], [1, 1, 1], [True] * 3)
    pos, radius = check(pos, radius, tree, np.arange(0, n, 31))
    pos = np.mod(pos + rng.normal(scale=0.02, size=pos.shape), 1.0)
    tree.refit(pos, radius)  # same topology, fresh boxes
    off, cnt, lst = tree.neighbours(np.arange(0, n, 31), pos, radius)
    for t, i in enumerate(range(0, n, 31)):
        assert set(lst[off[t]:off[t] + cnt[t]]) == brute(pos, radius, i, tree.box_size,
                                                          tree.periodic)


@pytest.mark.parametrize("thin", [0.3, 2.0])
def test_grouped_walks_give_each_targets_own_list(thin):
    """Every particle a target (the integrator's all-active case, where the targets of a leaf
    share a walk): the lists equal brute force, and equal, entry for entry and in order, the
    lists of the same targets asked for one at a time (a walk of their own). A thin periodic
    z (0.3 of the box, radii up to 0.12) takes the per-pair image path of leaves near half the
    box."""
    rng = np.random.default_rng(7)
    n = 3000
    size = np.array([1.0, 1.0, thin])
    pos = rng.random((n, 3)) * size
    radius = rng.uniform(0.03, 0.12, n)
    tree = Tree(3, [0, 0, 0], size, [True, True, True])
    pos, radius = check(pos, radius, tree, np.arange(n))
    off, cnt, lst = tree.neighbours(np.arange(n), pos, radius)
    for i in range(0, n, 7):
        o1, c1, l1 = tree.neighbours(np.array([i]), pos, radius)
        assert np.array_equal(l1[o1[0]:o1[0] + c1[0]], lst[off[i]:off[i] + cnt[i]])
