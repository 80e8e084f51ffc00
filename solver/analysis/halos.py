"""Halo finding for the zoom initial conditions and the cluster analysis.

Plain arrays in, plain numbers and arrays out; positions in physical code units (kpc, snapshots
store physical coordinates), masses in 1e10 Msun, densities in 1e10 Msun / kpc^3 (the caller
passes the reference density, e.g. ``Cosmology().rho_crit(z)``). Open (non-periodic) space: the
cosmological runs are isolated spheres.

Three standard pieces and their combination:

* ``shrinking_sphere_centre`` -- the iterated centre of mass in a shrinking sphere (Power et al.
  2003, MNRAS 338, 14, sec. 2.5: radius reduced by 2.5 per cent per step);
* ``spherical_overdensity`` -- r200 and M200: the radius within which the mean density is
  delta times a reference density (Lacey & Cole 1994; Navarro, Frenk & White 1997 with
  delta = 200 and the critical density);
* ``friends_of_friends`` -- the percolation groups of Davis, Efstathiou, Frenk & White (1985,
  ApJ 292, 371), linking length b = 0.2 of the mean interparticle spacing chosen by the caller;
* ``find_halo`` -- the FOF group whose M200 about its shrinking-sphere centre is nearest a target
  mass (the zoom procedure's choice of cluster in the parent run).

Why nothing more is hand-made: the costly parts are the neighbour search and the graph
percolation, and scipy provides both, exactly, in compiled code:
``scipy.spatial.cKDTree.query_pairs(l, output_type="ndarray")`` returns every pair closer than
the linking length as one (M, 2) int array, and ``scipy.sparse.csgraph.connected_components``
labels the connected components of that graph -- which is the FOF definition itself. Nothing is
approximated, so a hand-written union-find or linked-cell FOF (or a numba kernel) would only
reproduce the same labels with more code to test. ``query_pairs`` is the memory-efficient choice:
16 bytes per pair, against ``cKDTree.sparse_distance_matrix``'s dictionary of keys holding float
distances nobody needs; the pairs are fed to connected_components in chunks (``_components``), so
the sparse graph (float64 data, int32 indices and a transpose: ~24 bytes per edge) never holds
more than ``PAIR_CHUNK`` edges. Pairs per particle are (4 pi / 3) b^3 = 0.034 times the local
overdensity, independent of resolution: 63-77 for the tests' NFW cluster (c = 5, sampled to the
centre), i.e. 8.4e7 pairs (1.3 GB, 2.3 GB peak) for 1.08e6 particles. The rest (centres,
enclosed-mass profiles) is vectorised numpy on subsets found with the same tree.
"""
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

SO_MIN_PARTICLES = 10  # spherical-overdensity crossings need this many particles inside
POWER_SHRINK = 0.975  # Power et al. (2003) sec. 2.5: the sphere's radius is cut by 2.5% a step


def _masses(mass, n):
    m = np.asarray(mass, dtype=float)
    if m.ndim == 0:
        return np.full(n, float(m))
    if m.shape != (n,):
        raise ValueError(f"mass has shape {m.shape}, expected ({n},) or a scalar")
    return m


def _positions(pos):
    pos = np.asarray(pos, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ValueError(f"positions must have shape (N, 3), got {pos.shape}")
    return pos


def _stop_count(n, min_particles):
    """Particles at which the shrinking sphere stops: ``min_particles``, or a tenth of the set
    (at least 2) when the set is small -- Power et al. stop at 1000 particles or 1 per cent of
    the high-resolution particles, whichever is smaller; the default 100 suits haloes of 1e3
    to 1e6 particles, and the 10% floor keeps small FOF groups from collapsing onto a single
    particle (or stopping before the first step)."""
    return int(max(1, min(min_particles, max(2, n // 10))))


def shrinking_sphere_centre(pos, mass, start=None, radius=None, shrink=POWER_SHRINK,
                            min_particles=100):
    """The shrinking-sphere centre of a particle set (Power et al. 2003, sec. 2.5).

    Starting from the sphere of ``radius`` about ``start`` (defaults: the centre of mass of all
    the particles and the distance from it to the farthest one), repeatedly: set the centre to
    the centre of mass of the particles inside the current sphere, then multiply the radius by
    ``shrink`` (default 0.975, Power et al.'s 2.5 per cent per step) and re-centre the sphere on
    the new centre of mass. The iteration stops when the sphere holds fewer than
    ``min(min_particles, max(2, N // 10))`` particles; the centre of mass of the last sphere with
    at least that many particles is returned (``start`` itself if the first sphere already holds
    fewer). Each sphere is the full sphere about the latest centre, not its intersection with
    the earlier spheres; for speed the particles are selected from a cached superset that
    provably contains the sphere, so a step costs the particles near the sphere, not all N.

    Parameters: pos (N, 3); mass (N,) or scalar; start (3,) or None; radius float or None.
    Returns the centre, an array of shape (3,).
    """
    pos = _positions(pos)
    n = len(pos)
    if n == 0:
        raise ValueError("shrinking_sphere_centre: no particles")
    mass = _masses(mass, n)
    if not 0.0 < shrink < 1.0:
        raise ValueError(f"shrink must be in (0, 1), got {shrink}")
    n_stop = _stop_count(n, min_particles)
    mtot = mass.sum()
    centre = (np.asarray(start, dtype=float) if start is not None
              else (mass[:, None] * pos).sum(axis=0) / mtot)
    if radius is None:
        radius = float(np.sqrt(((pos - centre) ** 2).sum(axis=1).max())) * (1.0 + 1e-12)
        radius = max(radius, np.finfo(float).tiny)
    r = float(radius)
    r_floor = 1e-12 * r  # coincident particles (>= n_stop of them) would never thin out
    # Work on a cached superset: the particles within `reach` of `anchor`, which contains the
    # sphere (centre, r) while |centre - anchor| + r <= reach. It is re-cut to REACH x r about
    # the current centre whenever it has become much larger than needed, and rebuilt from all
    # the particles in the (rare) step where the centre moves out of it.
    xyz_all = np.ascontiguousarray(pos.T)
    buf1, buf2 = np.empty(n), np.empty(n)  # preallocated: numpy temporaries dominate otherwise
    anchor, reach = centre.copy(), np.inf
    xyz, w = xyz_all, mass
    while True:
        off = float(np.sqrt(((centre - anchor) ** 2).sum()))
        if off + r > reach:
            anchor, reach, xyz, w, off = centre.copy(), np.inf, xyz_all, mass, 0.0
        m = len(w)
        d2, tmp = buf2[:m], buf1[:m]
        np.subtract(xyz[0], centre[0], out=tmp)
        np.multiply(tmp, tmp, out=d2)
        for k in (1, 2):
            np.subtract(xyz[k], centre[k], out=tmp)
            np.multiply(tmp, tmp, out=tmp)
            np.add(d2, tmp, out=d2)
        if off + r < reach / _RECUT:
            keep = d2 <= (_REACH * r) ** 2
            anchor, reach = centre.copy(), _REACH * r
            xyz, w = xyz[:, keep], w[keep]
            m = len(w)
            d2[:m] = d2[keep]
            d2 = d2[:m]
        inside = d2 <= r * r
        if int(np.count_nonzero(inside)) < n_stop or r < r_floor:
            return centre
        wi = np.multiply(w, inside, out=buf1[:m])
        centre = (xyz @ wi) / wi.sum()
        r *= shrink


_REACH = 1.2  # the superset's radius in units of the sphere's when it is re-cut
_RECUT = 1.1  # re-cut once the sphere's reach has fallen below reach / _RECUT


def _so_crossing(r_sorted, m_cum, threshold, min_particles=1):
    """The first outward crossing of the discrete mean enclosed density through ``threshold``.

    ``r_sorted``: particle radii in increasing order; ``m_cum``: mass within and including each.
    Between particles j and j+1 the enclosed mass is the constant M_j, so the mean density
    M_j / (4 pi r^3 / 3) falls continuously from its value at r_j to its value at r_{j+1} (then
    jumps up by the next particle). The crossing is the first gap j -- from the first particle at
    which the density reaches the threshold outward -- whose density at its outer end is below
    the threshold; inside that gap the equation is solved exactly:
    r200 = (3 M_j / (4 pi threshold))^(1/3), M200 = M_j. Returns (r200, m200, j, n), with j the
    index of the last particle inside r200 (j == n - 1: beyond the outermost particle), or None
    when the density never reaches the threshold. Crossings with fewer than ``min_particles``
    inside are skipped: a profile of a few particles is shot noise (a lone particle at the centre
    has an arbitrarily high enclosed density).
    """
    n = len(r_sorted)
    vol = 4.0 / 3.0 * np.pi
    with np.errstate(divide="ignore", invalid="ignore"):
        rho_in = m_cum / (vol * r_sorted ** 3)           # at r_j (inclusive of particle j)
        rho_out = np.empty(n)
        rho_out[:-1] = m_cum[:-1] / (vol * r_sorted[1:] ** 3)  # just before particle j+1
    rho_out[-1] = 0.0                                     # nothing beyond the outermost
    reached = rho_in >= threshold
    reached[:min(min_particles, n) - 1] = False
    if not reached.any():
        return None
    start = int(np.argmax(reached))
    j = start + int(np.argmax(rho_out[start:] < threshold))
    m200 = float(m_cum[j])
    r200 = float((m200 / (vol * threshold)) ** (1.0 / 3.0))
    return r200, m200, j, n


def _no_overdensity_error(centre, rho_ref, delta, rho_max):
    return ValueError(
        f"the mean density enclosed about centre {np.array2string(np.asarray(centre), precision=4)}"
        f" never reaches delta * rho_ref = {delta:g} x {rho_ref:.4g} = {delta * rho_ref:.4g} "
        f"(its maximum over the particles is {rho_max:.4g}): no halo there")


def spherical_overdensity(pos, mass, centre, rho_ref, delta=200.0,
                          min_particles=SO_MIN_PARTICLES):
    """(r200, m200): the radius within which the mean density equals delta * rho_ref, and the mass
    inside it (the spherical-overdensity mass, e.g. M200c of Navarro, Frenk & White 1997 with
    rho_ref the critical density rho_crit(z); Lacey & Cole 1994 for the definition in general).

    Computed from the particles sorted by distance from ``centre`` (all of them: pass every
    species that contributes, not only a halo's FOF members). Moving outward, the mean enclosed
    density M(<r) / (4 pi r^3 / 3) of a particle set is piecewise r^-3 between consecutive
    particles, so the crossing is interpolated between the two particles that bracket it by
    solving that exactly: with M_j the mass of the particles out to and including the last one
    inside, r200 = (3 M_j / (4 pi delta rho_ref))^(1/3) and m200 = M_j, which satisfy both
    m200 = (4 pi / 3) delta rho_ref r200^3 and m200 = (mass of the particles within r200). The
    crossing taken is the first one outward from the centre (a neighbouring halo farther out
    cannot capture it), among those with at least ``min_particles`` inside. If the density stays
    above the threshold out to the outermost particle, r200 lies beyond it (exact only if nothing
    is missing outside the set).

    Raises ValueError if the mean enclosed density about ``centre`` never reaches
    delta * rho_ref.
    """
    pos = _positions(pos)
    n = len(pos)
    mass = _masses(mass, n)
    if n == 0:
        raise ValueError("spherical_overdensity: no particles")
    centre = np.asarray(centre, dtype=float)
    r = np.sqrt(((pos - centre) ** 2).sum(axis=1))
    order = np.argsort(r, kind="stable")
    r_sorted, m_cum = r[order], np.cumsum(mass[order])
    found = _so_crossing(r_sorted, m_cum, delta * rho_ref, min_particles)
    if found is None:
        with np.errstate(divide="ignore"):
            rho_max = float(np.max(m_cum / (4.0 / 3.0 * np.pi * r_sorted ** 3)))
        raise _no_overdensity_error(centre, rho_ref, delta, rho_max)
    return found[0], found[1]


PAIR_CHUNK = 1 << 22  # pairs merged per connected_components call (~0.2 GB of graph at most)


def _components(pairs, n):
    """Connected components of the graph on n nodes with edges ``pairs`` (M, 2), merged a chunk
    of pairs at a time: each chunk's edges are mapped onto the components found so far, the
    edges inside one component (most of them, in a halo) dropped, and connected_components run
    on the graph of the current components -- exact (a component of the union is a component of
    the components' graph), with the sparse graph's memory bounded by the chunk rather than
    growing as 24 bytes per pair (float64 data + int32 index, and a transpose for undirected)."""
    labels = np.arange(n, dtype=np.int64)
    n_comp = n
    for s in range(0, len(pairs), PAIR_CHUNK):
        a = labels[pairs[s:s + PAIR_CHUNK, 0]]
        b = labels[pairs[s:s + PAIR_CHUNK, 1]]
        cross = a != b
        if not cross.any():
            continue
        a, b = a[cross], b[cross]
        graph = coo_matrix((np.ones(len(a), dtype=np.int8), (a, b)), shape=(n_comp, n_comp))
        n_comp, comp = connected_components(graph, directed=False)
        labels = comp[labels]
    return labels


def friends_of_friends(pos, linking_length, min_members=2):
    """Friends-of-friends group labels (Davis et al. 1985): two particles closer than
    ``linking_length`` are friends, and a group is a maximal set connected by friendship
    (the connected components of the friendship graph). The standard choice is
    linking_length = 0.2 x the mean interparticle spacing (m_p / rho_mean)^(1/3) of the
    (high-resolution) particles, which the caller computes.

    Returns an int array of shape (N,): groups with at least ``min_members`` particles are
    labelled 0, 1, 2, ... in order of decreasing size (equal sizes: by lowest particle index),
    and every other particle -- singletons always, being groups of one -- gets -1.
    """
    pos = _positions(pos)
    n = len(pos)
    if n == 0:
        return np.empty(0, dtype=np.int64)
    if not linking_length > 0:
        raise ValueError(f"linking_length must be > 0, got {linking_length}")
    pairs = cKDTree(pos).query_pairs(float(linking_length), output_type="ndarray")
    comp = _components(pairs, n)
    del pairs
    sizes = np.bincount(comp)
    first = np.full(len(sizes), n, dtype=np.int64)
    np.minimum.at(first, comp, np.arange(n))
    order = np.lexsort((first, -sizes))  # decreasing size, then lowest particle index
    keep = sizes[order] >= max(min_members, 2)
    new = np.full(len(sizes), -1, dtype=np.int64)
    new[order[keep]] = np.arange(np.count_nonzero(keep))
    return new[comp]


def _so_about(tree, pos, mass, centre, threshold, r_guess):
    """spherical_overdensity about ``centre`` over all particles, reading only those within a
    ball that grows (x2) until the crossing falls inside it. Returns (r200, m200, n200) or None
    when the density never reaches the threshold."""
    n_all = len(pos)
    r_ball = r_guess
    while True:
        idx = np.asarray(tree.query_ball_point(centre, r_ball), dtype=np.int64)
        if len(idx) == 0:
            r_ball *= 2.0
            continue
        r = np.sqrt(((pos[idx] - centre) ** 2).sum(axis=1))
        order = np.argsort(r, kind="stable")
        found = _so_crossing(r[order], np.cumsum(mass[idx][order]), threshold,
                             SO_MIN_PARTICLES)
        if found is None:
            # the ball holds every particle within r_ball, so the density profile inside it is
            # exact: the group's centre never reaches the threshold within 1.5 times the radius
            # its own FOF mass would have at the threshold density -- it has no M200 of its own
            return None
        r200, m200, j, n = found
        if j < n - 1 or len(idx) == n_all:
            return r200, m200, j + 1
        if r200 <= r_ball:  # crossing beyond the last particle but inside the ball: exact
            return r200, m200, j + 1
        r_ball = max(2.0 * r_ball, 1.01 * r200)


def find_halo(pos, mass, rho_ref, target_mass, linking_length, region_centre=None,
              region_radius=None, min_members=20, factor=3.0, delta=200.0,
              shrink=POWER_SHRINK, min_particles=100):
    """The halo nearest ``target_mass``: FOF groups (``friends_of_friends`` with
    ``linking_length``, at least ``min_members`` particles) are centred by the shrinking sphere
    (``shrinking_sphere_centre`` on the group's own particles, from their centre of mass), those
    centred farther than ``region_radius`` from ``region_centre`` are dropped (the caller
    excludes the edge of an isolated sphere; ``region_centre`` defaults to the centre of mass of
    all particles, and no cut is made without ``region_radius``), and each remaining group's M200
    is computed about its centre over ALL the particles (``spherical_overdensity`` with
    ``delta``, ``rho_ref``). The group whose M200 is nearest the target in log, |ln(M200 /
    target)|, is returned as a dict:

        centre (3,), r200, m200, n200 (particles within r200), fof_label, fof_size, fof_mass,
        members (indices of the FOF group's particles), n_candidates, candidate_labels,
        candidate_m200 (every candidate's M200, by label), ranked (every candidate as a dict
        centre, r200, m200, n200, fof_label, nearest the target first).

    M200 is found from the particles within a ball about the centre, grown until it holds the
    crossing; a group about whose centre the mean density does not reach delta * rho_ref within
    1.5 times the radius its FOF mass would have at that density has no M200 and is skipped.
    Raises ValueError, naming the target and the range of M200 found, if the chosen group is not
    within a factor ``factor`` of the target (or if there is no candidate at all).
    """
    pos = _positions(pos)
    n = len(pos)
    mass = _masses(mass, n)
    if not target_mass > 0:
        raise ValueError(f"target_mass must be > 0, got {target_mass}")
    threshold = delta * rho_ref
    labels = friends_of_friends(pos, linking_length, min_members=min_members)
    n_groups = int(labels.max()) + 1 if n else 0
    where = ""
    if region_radius is not None:
        if region_centre is None:
            region_centre = (mass[:, None] * pos).sum(axis=0) / mass.sum()
        region_centre = np.asarray(region_centre, dtype=float)
        where = (f", centred within {region_radius:.4g} of "
                 f"{np.array2string(region_centre, precision=4)}")
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(n_groups + 1))
    tree = cKDTree(pos)
    cand = []
    for g in range(n_groups):
        members = order[bounds[g]:bounds[g + 1]]
        gpos, gmass = pos[members], mass[members]
        centre = shrinking_sphere_centre(gpos, gmass, shrink=shrink, min_particles=min_particles)
        if region_radius is not None and np.sqrt(((centre - region_centre) ** 2).sum()) > \
                region_radius:
            continue
        fof_mass = float(gmass.sum())
        r_guess = 1.5 * (fof_mass / (4.0 / 3.0 * np.pi * threshold)) ** (1.0 / 3.0)
        so = _so_about(tree, pos, mass, centre, threshold, r_guess)
        if so is None:
            continue
        cand.append((g, centre, so[0], so[1], so[2], members, fof_mass))
    if not cand:
        raise ValueError(
            f"no halo for target M200 = {target_mass:.4g}: no FOF group with >= {min_members} "
            f"members{where} reaches a mean enclosed density of {delta:g} x rho_ref "
            f"({n_groups} groups in all)")
    m200s = np.array([c[3] for c in cand])
    best = int(np.argmin(np.abs(np.log(m200s / target_mass))))
    g, centre, r200, m200, n200, members, fof_mass = cand[best]
    if not (target_mass / factor <= m200 <= target_mass * factor):
        raise ValueError(
            f"no halo within a factor {factor:g} of the target M200 = {target_mass:.4g}: the "
            f"{len(cand)} FOF groups with >= {min_members} members{where} have M200 from "
            f"{m200s.min():.4g} to {m200s.max():.4g} (nearest {m200:.4g})")
    return {"centre": centre, "r200": r200, "m200": m200, "n200": int(n200),
            "fof_label": g, "fof_size": len(members), "fof_mass": fof_mass, "members": members,
            "n_candidates": len(cand), "candidate_labels": np.array([c[0] for c in cand]),
            "candidate_m200": m200s,
            "ranked": [{"centre": cand[i][1], "r200": cand[i][2], "m200": cand[i][3],
                        "n200": int(cand[i][4]), "fof_label": cand[i][0]}
                       for i in np.argsort(np.abs(np.log(m200s / target_mass)), kind="stable")]}
