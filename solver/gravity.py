"""Self-gravity of isolated (non-periodic) 3D domains: a Barnes-Hut walk over the project's
binary radix tree (solver/tree.py) with spline softening, gas and dark matter together; for
cosmological runs the short-range half of TreePM, whose long-range half is solver/pm.py.

Softening. Each particle carries a Plummer-equivalent softening eps (the GADGET-2 convention, the
numbers papers quote); its mass is spread as the M4 kernel with support h = 2.8 eps (Monaghan &
Lattanzio 1985; in the form of GADGET-2, Springel 2005), so phi(0) = -G m/eps and the force is
exactly Newton's beyond h. A pair uses h_ij = max(h_i, h_j), as GADGET-2 does for particles of
unequal softening: (i) it is symmetric, so pair forces are antisymmetric (direct summation conserves
momentum to round-off); (ii) in a zoom the heavy, coarse particles that stray into the refined
region stay as soft for the light particles as for each other, instead of about half as soft with
the average (eps_i + eps_j)/2, which would let them scatter the fine particles; (iii) the tree needs
only the largest softening in a node (tree.refit's node radius) to know when every pair in it is
Newtonian.

Walk. Nodes carry mass, centre of mass, the traceless quadrupole about it and its trace
(tree.multipoles). A node is accepted for a target at x only if the gap between x and the node's
box exceeds max(h_x, h_max(node)), so that every pair in it is Newtonian, and
    relative (the default): G M l^3 / r^5 <= alpha |a_old|, the size of the octupole term the
        quadrupole expansion leaves out, against the target's acceleration of the previous step
        (GADGET-2's eq. 18 with the exponents of the expansion's order; l: longest side of the
        node's box, r = |x - com|), and x outside the cube of half-side 0.6 l about the box
        centre (GADGET-2's safeguard); a run's first force uses the geometric one for a_old;
    geometric: r > l/theta + delta (delta: the offset of the com from the box centre; Barnes 1994).
Otherwise the node is opened, and the particles of an opened leaf are summed directly. Targets
walk in groups (those inside one node) that decide together where their bounding box allows and
per target elsewhere, carrying a bit mask of the members still walking; accepted nodes and opened
leaves are evaluated from lists, in vectorised loops over the targets of each entry's mask,
compacted into contiguous lanes (so no masked lane is computed) and padded to whole vectors (so
none runs in a scalar remainder loop): a target receives exactly the terms of its own walk in
the same order, so the forces of an active subset equal those of a full evaluation bit for bit.
Potentials come with the accelerations (self-pair excluded, zero at infinity). ``refit`` keeps
the topology but recomputes boxes and moments.

TreePM split (``field(..., split=r_s)``). The Newtonian kernel is split as erfc(r/2 r_s)/r +
erf(r/2 r_s)/r (GADGET-2, Springel 2005 sec. 3); the walk sums the first, with the factors of
split_terms on the monopole, quadrupole and trace terms, and skips nodes beyond
r_cut = CUTOFF r_s (where the short-range force is 1e-4 of Newton's) unless they lie within the
softening, whose pairs are summed here whatever r_cut (the mesh's part is not softened).

Why TreePM for cosmological runs. On nearly homogeneous matter (the initial conditions, an
expanding uniform sphere) the force on a particle is the small residue of large cancelling
contributions from distant shells, and a tree's truncation errors do not cancel: they bias the
residue radially (the same for lattices and random points, and with a randomly shifted tree, so
neither discreteness nor the tree's alignment), and the linear growth factor amplifies the bias
(x47 from z = 60 to 0: a -1% bias makes the inner region expand 8% too fast). A tree alone needs
the relative criterion at alpha ~1e-4 to bring it below 1e-4, at several times the cost; with the
distant shells on the mesh, which convolves the density exactly, the short-range walk at the
default alpha leaves 1e-6. benchmarks/bench_gravity.py measures the errors (the homogeneous
sphere's bias, rms errors on clustered matter and on the laptop zoom at z = 60 and 0, against
direct summation) and the costs (microseconds per target with all, 10% and 1% active), and
benchmarks/GRAVITY.md keeps the tables, with the comparison against pytreegrav that chose this
walk over it.

Units: G is a parameter (default 1, code units): a_i = -G sum_j m_j (x_i - x_j)/r_ij^3 and phi_i =
-G sum_j m_j/r_ij (softened inside h_ij), in whatever units pos, mass and G share.

For the integrator (all particles, gas and dark matter, in one set of arrays):
    tree = GravityTree()                        # quadrupole=True, leaf 8, groups of 63
    tree.build(pos, mass, eps)                  # after any reordering of the arrays; O(N log N)
    tree.refit(pos)                             # other steps, after the drift (same indexing)
    acc, phi = tree.field(targets, theta=THETA, G=G)                    # geometric, (nt, 3), (nt,)
    acc, phi = tree.field(targets, G=G, a_old=a_old[targets])           # relative criterion
    acc, phi = tree.field(targets, G=G, a_old=..., split=mesh.r_s)      # TreePM's short range
    dt = gravity_timestep(a_total[targets], eps[targets], eta=ETA)
    e_pot = potential_energy(mass, phi_all)     # at synchronisation points, targets=None
The tree keeps its own Morton-ordered copy and a map from the caller's indices, so it does not
reorder the caller's arrays; but a refit assumes the indexing of its build, so rebuild after the
state is reordered (e.g. after the SPH tree's sort).
"""
import math

import numba
import numpy as np
from numba import njit, prange
from numba.cpython.unsafe.numbers import trailing_zeros  # LLVM's cttz (numba's own intrinsic)

from .tree import STACK, build_nodes, morton_keys, multipoles, permute_rows, refit

SUPPORT = 2.8     # spline support h = 2.8 eps (eps: Plummer-equivalent softening, GADGET-2)
THETA = 0.7       # default opening angle (with quadrupoles)
ALPHA = 1e-3      # default tolerance of the relative criterion G M l^3 / r^5 <= alpha |a_old|
SAFEGUARD = 0.6   # relative criterion: open any node whose cube of half-side 0.6 l holds the target
LEAF_SIZE = 8     # particles per leaf of the gravity tree
GROUP_SIZE = 63   # targets sharing one walk (<= 63: one bit each in the walk's mask)
ETA = 0.025       # gravitational timestep parameter, dt = sqrt(2 eta eps / |a|)
CUTOFF = 6.5      # TreePM: no short-range interaction beyond r_cut = CUTOFF r_s (f1 = 1e-4 there)


# -- the softened pair interaction --------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def spline_pair(r2, h):
    """(fac, pot) of a unit point mass softened with the M4 spline of support h at squared
    distance r2: acceleration -fac * d (d = x_target - x_source), potential -pot (G = 1).

    Outside h it is Newton (fac = 1/r^3, pot = 1/r); inside, the field of the mass distributed as
    the M4 kernel W(r, h/2) (GADGET-2 eqs. in forcetree.c; Monaghan & Lattanzio 1985)."""
    if r2 >= h * h:
        rinv = 1.0 / np.sqrt(r2)
        return rinv * rinv * rinv, rinv
    hinv = 1.0 / h
    u = np.sqrt(r2) * hinv
    hinv3 = hinv * hinv * hinv
    if u < 0.5:
        fac = hinv3 * (32.0 / 3.0 + u * u * (32.0 * u - 38.4))
        pot = hinv * (2.8 - u * u * (16.0 / 3.0 + u * u * (6.4 * u - 9.6)))
    else:
        fac = hinv3 * (64.0 / 3.0 - 48.0 * u + 38.4 * u * u - 32.0 / 3.0 * u * u * u
                       - 1.0 / 15.0 / (u * u * u))
        pot = hinv * (3.2 - 1.0 / 15.0 / u
                      - u * u * (32.0 / 3.0 + u * (-16.0 + u * (9.6 - 32.0 / 15.0 * u))))
    return fac, pot


# -- tree geometry and grouping -----------------------------------------------------------------
@njit(cache=True, parallel=True)
def _opening_radii(node_lo, node_hi, node_com, theta, out):
    """Squared opening radius (l / theta + delta)^2 per node: l the longest side of the node's
    bounding box, delta the offset of its centre of mass from the box centre."""
    for nd in prange(node_lo.shape[0]):
        l = 0.0
        d2 = 0.0
        for k in range(3):
            l = max(l, node_hi[nd, k] - node_lo[nd, k])
            dc = node_com[nd, k] - 0.5 * (node_lo[nd, k] + node_hi[nd, k])
            d2 += dc * dc
        r = l / theta + np.sqrt(d2)
        out[nd] = r * r


@njit(cache=True, parallel=True)
def _relative_nodes(node_lo, node_hi, node_mass, order, err2, ctr, half):
    """Per node, for the relative criterion: (M l^order)^2 (l the longest side of its bounding
    box), the box centre and the half-side SAFEGUARD * l of the cube around it that no accepted
    node's target may lie in (GADGET-2, forcetree.c)."""
    for nd in prange(node_lo.shape[0]):
        l = 0.0
        for k in range(3):
            l = max(l, node_hi[nd, k] - node_lo[nd, k])
            ctr[nd, k] = 0.5 * (node_lo[nd, k] + node_hi[nd, k])
        e = node_mass[nd] * l ** order
        err2[nd] = e * e
        half[nd] = SAFEGUARD * l


@njit(cache=True, inline="always")
def _box_gap2(lx, ly, lz, ux, uy, uz, x, y, z):
    """Squared distance from (x, y, z) to the box [lx, ux] x [ly, uy] x [lz, uz] (0 inside)."""
    gx = max(lx - x, x - ux, 0.0)
    gy = max(ly - y, y - uy, 0.0)
    gz = max(lz - z, z - uz, 0.0)
    return gx * gx + gy * gy + gz * gz


@njit(cache=True, inline="always")
def _rpow(r2, npow):
    """r2^npow for npow 4 or 5, branch-free."""
    r8 = (r2 * r2) * (r2 * r2)
    return r8 * r2 if npow == 5 else r8


@njit(cache=True)
def _group_nodes(start, end, child, n, gmax):
    """Per sorted particle, the largest node holding it with at most gmax particles (or its leaf,
    if that is larger)."""
    nn = start.shape[0]
    grp = np.full(nn, -1, np.int64)
    gnode = np.empty(n, np.int64)
    for nd in range(nn):  # parents come before their children
        if grp[nd] < 0 and (end[nd] - start[nd] <= gmax or child[nd] < 0):
            grp[nd] = nd
        c = child[nd]
        if c >= 0:
            grp[c] = grp[nd]
            grp[c + 1] = grp[nd]
        else:
            for i in range(start[nd], end[nd]):
                gnode[i] = grp[nd]
    return gnode


@njit(cache=True)
def _groups(ranks, gnode, gmax):
    """Split targets (sorted tree indices) into groups of consecutive targets in one group node."""
    nt = ranks.shape[0]
    gs = np.empty(nt + 1, np.int64)
    ng = 0
    cur = 0
    for t in range(nt):
        if t == 0 or gnode[ranks[t]] != gnode[ranks[t - 1]] or t - cur >= gmax:
            gs[ng] = t
            ng += 1
            cur = t
    gs[ng] = nt
    return gs[:ng + 1].copy()


# -- the short-range kernel of TreePM (the long-range part: solver/pm.py) ----------------------
# exp(y) on [-4.5^2/32, 0]: the degree-7 Chebyshev interpolant as powers of y (relative error
# 2.6e-11, 8.3e-10 after split_terms' five squarings)
_EXP7 = (0.9999999999852675, 0.9999999970183884, 0.4999999007705401, 0.16666540518868753,
         0.041658761653907826, 0.008306268019589681, 0.0013369447702060787,
         0.00014499847557434395)


@njit(cache=True, inline="always", error_model="numpy")
def split_terms(r2, inv2rs):
    """(1/r, f0, f1, f2, f3) at the squared distance r2 > 0, where f_n are the factors at
    u = r inv2rs = r / 2 r_s of the split of -1/r into erfc(u)/r (short range) and erf(u)/r
    (long range):
        f0 = erfc u,  f1 = f0 + 2u e,  f2 = f1 + 4/3 u^3 e,  f3 = f2 + 8/15 u^5 e
    with e = exp(-u^2) / sqrt pi,
    the factors of the Newtonian potential, force and quadrupole terms (1 at r << r_s; the
    radial derivatives phi'/r, (phi'/r)'/r, ((phi'/r)'/r)'/r of -f0/r are f1/r^3, -3 f2/r^5,
    15 f3/r^7). Branch-free arithmetic so that loops over targets vectorise (a table lookup or
    a libm exp does not): erfc by Abramowitz & Stegun 7.1.26, t P(t) e with t = 1/(1 + p u),
    absolute error 1.4e-7 (tested), and exp(-u^2) as the 32nd power of a degree-7 polynomial
    at -u^2/32 (_EXP7); one division gives both 1/r and t: q = 1/(r (1 + p u)), 1/r = q (1 + p u),
    t = q r (the divisions and the exponential were most of a lane's cost: benchmarks/GRAVITY.md,
    "Where a walk's time goes now"). u is clamped at 4.5, where f3 < 1e-6 (no interaction
    reaches it: CUTOFF / 2 = 3.25)."""
    r = np.sqrt(r2)
    u = min(r * inv2rs, 4.5)
    d = 1.0 + 0.3275911 * u
    q = 1.0 / (r * d)
    rinv = q * d
    t = q * r
    y = -u * u / 32.0
    e = _EXP7[0] + y * (_EXP7[1] + y * (_EXP7[2] + y * (_EXP7[3] + y * (_EXP7[4] + y * (
        _EXP7[5] + y * (_EXP7[6] + y * _EXP7[7]))))))
    e = e * e
    e = e * e
    e = e * e
    e = e * e
    e = e * e
    f0 = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (
        -1.453152027 + t * 1.061405429)))) * e
    e *= 0.5641895835477563  # 1 / sqrt(pi)
    u3 = u * u * u
    f1 = f0 + 2.0 * u * e
    f2 = f1 + 4.0 / 3.0 * u3 * e
    f3 = f2 + 8.0 / 15.0 * u3 * u * u * e
    return rinv, f0, f1, f2, f3


SERIES = 0.05  # u below which the long-range kernel is taken from its series


@njit(cache=True, inline="always", error_model="numpy")
def _long_series(u, rs):
    """long_range_pair's (fac, pot) at u = r / 2 r_s < SERIES, by the series."""
    u2 = u * u
    c = 2.0 / math.sqrt(math.pi)
    return (c * (2.0 / 3.0 - 0.4 * u2 + u2 * u2 / 7.0 - u2 * u2 * u2 / 27.0) / (8.0 * rs ** 3),
            c * (1.0 - u2 / 3.0 + u2 * u2 / 10.0) / (2.0 * rs))


@njit(cache=True, error_model="numpy")
def long_range_pair(r, rs):
    """(fac, pot) of the long-range kernel at r: acceleration -fac d, potential -pot (G = 1):
    fac = (erf u - 2u exp(-u^2)/sqrt pi) / r^3 and pot = erf(u) / r, finite at r = 0 (a series
    below u = SERIES, where the difference cancels)."""
    u = 0.5 * r / rs
    if u < SERIES:
        return _long_series(u, rs)
    return ((math.erf(u) - 2.0 * u * math.exp(-u * u) / math.sqrt(math.pi)) / r ** 3,
            math.erf(u) / r)


@njit(cache=True, inline="always", error_model="numpy")
def _short_pair(r2, h, rs, inv2rs):
    """(fac, pot) of the short-range part of spline_pair (rs > 0, inv2rs = 0.5 / rs): Newtonian
    pairs f1/r^3 and f0/r (as in the vectorised pass of _flush_leaves, bit for bit), softened
    ones the spline minus the long-range kernel."""
    if r2 >= h * h:
        rinv, f0, f1, f2, f3 = split_terms(r2, inv2rs)
        return f1 * (rinv * rinv * rinv), f0 * rinv
    fac, pot = spline_pair(r2, h)
    lfac, lpot = long_range_pair(np.sqrt(r2), rs)
    return fac - lfac, pot - lpot


# -- the walk -----------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _node_field(dx, dy, dz, m, q0, q1, q2, q3, q4, q5, tr, quad, split, inv2rs):
    """Field of a node (mass m, second moments q = traceless Q and trace T) at d = x - com:
    a = -f1 m d/r^3 + f2 Q d/r^5 - 5/2 f3 (d.Q.d) d/r^7 + 5/2 (f2 - f3) T d/r^5,
    phi = -f0 m/r - f2 (d.Q.d)/(2 r^5) + (f1 - f2) T/(2 r^3)  (G = 1), with the f_n of
    split_terms for the short-range kernel (split, inv2rs = 1 / 2 r_s) and f_n = 1 for
    Newton's, where
    the trace terms vanish (the multipole expansion of the kernel, sec. 2 of Springel 2005 for
    monopoles; the trace enters because the split kernel is not harmonic)."""
    r2 = dx * dx + dy * dy + dz * dz
    if split:
        rinv, f0, f1, f2, f3 = split_terms(r2, inv2rs)
    else:
        rinv = 1.0 / np.sqrt(r2)
        f0 = f1 = f2 = f3 = 1.0
    rinv2 = rinv * rinv
    mr3 = m * rinv * rinv2 * f1
    ax = -mr3 * dx
    ay = -mr3 * dy
    az = -mr3 * dz
    p = -m * rinv * f0
    if quad:
        qx = q0 * dx + q3 * dy + q4 * dz
        qy = q3 * dx + q1 * dy + q5 * dz
        qz = q4 * dx + q5 * dy + q2 * dz
        dqd = dx * qx + dy * qy + dz * qz
        r5 = rinv2 * rinv2 * rinv
        c = -2.5 * f3 * dqd * r5 * rinv2
        p -= 0.5 * f2 * dqd * r5
        if split:
            c += 2.5 * (f2 - f3) * tr * r5
            p += 0.5 * (f1 - f2) * tr * r5 * r2
        ax += f2 * qx * r5 + c * dx
        ay += f2 * qy * r5 + c * dy
        az += f2 * qz * r5 + c * dz
    return ax, ay, az, p


LIST_CAP = 1024   # interaction-list entries buffered per group before they are evaluated
PAD = 8           # compacted lanes come in multiples of this (8 doubles: an AVX-512 vector)


@njit(cache=True, inline="always")
def _padded(n):
    """n rounded up to a multiple of PAD."""
    return (n + PAD - 1) // PAD * PAD


@njit(cache=True, inline="always", error_model="numpy")
def _add_node(n, cx, cy, cz, x, y, z, m, q0, q1, q2, q3, q4, q5, tr, quad, split, inv2rs,
              ax, ay, az, ap):
    """The field of one node on the n compacted lanes (called with constant flags, so that the
    loop vectorises)."""
    for k in range(n):
        fx, fy, fz, p = _node_field(cx[k] - x, cy[k] - y, cz[k] - z, m, q0, q1, q2, q3, q4,
                                    q5, tr, quad, split, inv2rs)
        ax[k] += fx
        ay[k] += fy
        az[k] += fz
        ap[k] += p


@njit(cache=True, inline="always")
def _gather(msk, gn, tx, ty, tz, th, tself, ax, ay, az, ap, lane, cx, cy, cz, ch, cself,
            cax, cay, caz, cap):
    """Compact the lanes of the mask: their positions, softenings, particle indices and
    running sums into the first n entries of the c-arrays (lane[k]: the target of entry k),
    and copy the first entry into the rest up to _padded(n), whose sums are never scattered.
    Returns n. The sums are carried, not restarted, so a target adds its terms in the same
    order and association whatever the others in its group do. Only the mask's set bits are
    visited (trailing_zeros: LLVM's cttz): a test of every lane mispredicted its branch so often
    that a gather and scatter cost 286 ns for a 33-lane group (now 107) (benchmarks/GRAVITY.md).

    Why the padding: the loops over the lanes then run in whole vectors only. A loop's remainder
    runs scalar, where a node term costs ~10x a vector lane's (its square root, division and
    polynomials in one latency-bound chain: 76 ns a lane-term over 5 lanes, 8.7 over 8), and an
    entry averages 13 lanes; a padded lane computes a valid term (the first target's, so no
    division by zero), and each target's terms are the same IEEE operations as before."""
    n = 0
    m = msk
    while m != 0:
        t = trailing_zeros(m)
        m &= m - 1
        lane[n] = t
        cx[n] = tx[t]
        cy[n] = ty[t]
        cz[n] = tz[t]
        ch[n] = th[t]
        cself[n] = tself[t]
        cax[n] = ax[t]
        cay[n] = ay[t]
        caz[n] = az[t]
        cap[n] = ap[t]
        n += 1
    for k in range(n, _padded(n)):
        cx[k] = cx[0]
        cy[k] = cy[0]
        cz[k] = cz[0]
        ch[k] = ch[0]
        cself[k] = cself[0]
        cax[k] = 0.0
        cay[k] = 0.0
        caz[k] = 0.0
        cap[k] = 0.0
    return n


@njit(cache=True, inline="always")
def _offset(cx, cy, cz, k, x, y, z):
    """(dx, dy, dz, r2): lane k's offset from (x, y, z) and its square."""
    dx = cx[k] - x
    dy = cy[k] - y
    dz = cz[k] - z
    return dx, dy, dz, dx * dx + dy * dy + dz * dz


@njit(cache=True, inline="always")
def _scatter(n, lane, cax, cay, caz, cap, ax, ay, az, ap):
    """Write the compacted running sums back to their lanes (the inverse of _gather)."""
    for k in range(n):
        t = lane[k]
        ax[t] = cax[k]
        ay[t] = cay[k]
        az[t] = caz[k]
        ap[t] = cap[k]


@njit(cache=True, error_model="numpy")
def _flush_nodes(nodes, masks, ne, gn, tx, ty, tz, th, tself, node_mass, node_com, node_quad,
                 quad, rs, work, iwork, ax, ay, az, ap):
    """Add the field of the listed nodes to the targets in each entry's mask.

    The lanes of a mask are compacted (_gather) once for each run of entries sharing it, so the
    loops over targets compute only the terms that are kept, in contiguous vectorised passes
    (computing every lane of a mask and zeroing the masked ones cost 1.5x the kept node terms
    and 3x the leaf terms on the laptop zoom: benchmarks/GRAVITY.md, "Where a cosmological
    run's time goes"; the gain, "Compacted lanes")."""
    split = rs > 0.0
    inv2rs = 0.5 / rs if split else 0.0
    cx, cy, cz, ch = work[0], work[1], work[2], work[3]
    cax, cay, caz, cap = work[4], work[5], work[6], work[7]
    lane, cself = iwork[0], iwork[1]
    prev = 0
    n = npad = 0
    for e in range(ne):
        nd = nodes[e]
        if masks[e] != prev:
            _scatter(n, lane, cax, cay, caz, cap, ax, ay, az, ap)
            prev = masks[e]
            n = _gather(prev, gn, tx, ty, tz, th, tself, ax, ay, az, ap, lane, cx, cy, cz, ch,
                        cself, cax, cay, caz, cap)
            npad = _padded(n)
        x = node_com[nd, 0]
        y = node_com[nd, 1]
        z = node_com[nd, 2]
        m = node_mass[nd]
        q0 = node_quad[nd, 0]
        q1 = node_quad[nd, 1]
        q2 = node_quad[nd, 2]
        q3 = node_quad[nd, 3]
        q4 = node_quad[nd, 4]
        q5 = node_quad[nd, 5]
        tr = node_quad[nd, 6]
        if quad and split:  # constant flags in each loop, so that it vectorises
            _add_node(npad, cx, cy, cz, x, y, z, m, q0, q1, q2, q3, q4, q5, tr, True, True,
                      inv2rs, cax, cay, caz, cap)
        elif quad:
            _add_node(npad, cx, cy, cz, x, y, z, m, q0, q1, q2, q3, q4, q5, tr, True, False,
                      inv2rs, cax, cay, caz, cap)
        elif split:
            _add_node(npad, cx, cy, cz, x, y, z, m, q0, q1, q2, q3, q4, q5, tr, False, True,
                      inv2rs, cax, cay, caz, cap)
        else:
            _add_node(npad, cx, cy, cz, x, y, z, m, q0, q1, q2, q3, q4, q5, tr, False, False,
                      inv2rs, cax, cay, caz, cap)
    _scatter(n, lane, cax, cay, caz, cap, ax, ay, az, ap)


@njit(cache=True, error_model="numpy")
def _flush_leaves(nodes, masks, ne, gn, tx, ty, tz, th, tself, pos, mass, hs, start, end, rs,
                  work, iwork, soft, ax, ay, az, ap):
    """Add the softened pair forces of the particles of the listed leaves (self excluded), the
    short-range part of them if rs > 0, to the targets in each entry's mask (compacted as in
    _flush_nodes).

    A vectorised pass over the lanes adds the Newtonian pairs and flags those inside the
    softening (or at r = 0, which includes the target itself); if there are any, a second
    vectorised pass adds their spline terms, less the long-range kernel's series (all but the
    target itself), and a scalar pass the rare ones beyond the series' range (u >= SERIES). The
    same IEEE operations as _short_pair's, lane by lane (a scalar pass over every softened pair
    was a tenth of the walk of the shortest steps' targets in the laptop halo at z = 0:
    benchmarks/GRAVITY.md, "Padded lanes")."""
    split = rs > 0.0
    inv2rs = 0.5 / rs if split else 0.0
    cx, cy, cz, ch = work[0], work[1], work[2], work[3]
    cax, cay, caz, cap = work[4], work[5], work[6], work[7]
    lane, cself = iwork[0], iwork[1]
    prev = 0
    n = npad = 0
    for e in range(ne):
        nd = nodes[e]
        if masks[e] != prev:
            _scatter(n, lane, cax, cay, caz, cap, ax, ay, az, ap)
            prev = masks[e]
            n = _gather(prev, gn, tx, ty, tz, th, tself, ax, ay, az, ap, lane, cx, cy, cz, ch,
                        cself, cax, cay, caz, cap)
            npad = _padded(n)
        for j in range(start[nd], end[nd]):
            xj = pos[j, 0]
            yj = pos[j, 1]
            zj = pos[j, 2]
            mj = mass[j]
            hj = hs[j]
            nsoft = 0
            for k in range(npad):
                dx, dy, dz, r2 = _offset(cx, cy, cz, k, xj, yj, zj)
                h = max(ch[k], hj)
                newton = (r2 >= h * h) & (r2 > 0.0)
                if split:  # as in _short_pair (r2 = 1 stands in where the pair is not used)
                    rinv, f0, f1, f2, f3 = split_terms(r2 if newton else 1.0, inv2rs)
                    rinv = rinv if newton else 0.0
                    fac = f1 * (rinv * rinv * rinv)
                    pot = f0 * rinv
                else:  # as in spline_pair
                    rinv = 1.0 / np.sqrt(r2) if newton else 0.0
                    fac = rinv * rinv * rinv
                    pot = rinv
                cax[k] -= mj * fac * dx
                cay[k] -= mj * fac * dy
                caz[k] -= mj * fac * dz
                cap[k] -= mj * pot
                soft[k] = not newton
                nsoft += soft[k]
            if nsoft == 0:
                continue
            nslow = 0
            for k in range(npad):
                dx, dy, dz, r2 = _offset(cx, cy, cz, k, xj, yj, zj)
                fac, pot = spline_pair(r2, max(ch[k], hj))
                pair = soft[k] & (j != cself[k])
                if split:
                    u = 0.5 * np.sqrt(r2) / rs  # as long_range_pair's
                    lfac, lpot = _long_series(u, rs)
                    fac -= lfac
                    pot -= lpot
                    slow = pair & (u >= SERIES)
                    pair = pair & (u < SERIES)
                    nslow += slow
                cax[k] -= mj * fac * dx if pair else 0.0
                cay[k] -= mj * fac * dy if pair else 0.0
                caz[k] -= mj * fac * dz if pair else 0.0
                cap[k] -= mj * pot if pair else 0.0
            if nslow == 0:
                continue
            for k in range(n):
                dx, dy, dz, r2 = _offset(cx, cy, cz, k, xj, yj, zj)
                if soft[k] and j != cself[k] and 0.5 * np.sqrt(r2) / rs >= SERIES:
                    fac, pot = _short_pair(r2, max(ch[k], hj), rs, inv2rs)
                    cax[k] -= mj * fac * dx
                    cay[k] -= mj * fac * dy
                    caz[k] -= mj * fac * dz
                    cap[k] -= mj * pot
    _scatter(n, lane, cax, cay, caz, cap, ax, ay, az, ap)


@njit(cache=True, inline="always")
def _lane_reach(gn, tx, ty, tz, th, box, hn, rcut2):
    """The mask of the targets t within whose r_cut (rcut2 = r_cut^2) or softening the node's
    box (lx, ly, lz, ux, uy, uz) lies (the node's values in scalars, so that the loop over the
    lanes vectorises)."""
    lx, ly, lz, ux, uy, uz = box
    bits = np.int64(0)
    for t in range(gn):
        h1 = max(th[t], hn)
        ok = _box_gap2(lx, ly, lz, ux, uy, uz, tx[t], ty[t], tz[t]) <= max(rcut2, h1 * h1)
        bits |= np.int64(ok) << t
    return bits


@njit(cache=True, inline="always")
def _lane_tests(gn, tx, ty, tz, th, tacc, centres, box, ml2, hl, npow, r2o, hn, rel, near):
    """The mask of the targets t that accept a node (centre of mass and box centre ``centres``,
    ``box`` its bounds: the relative criterion with its safeguard cube if rel, else the geometric
    radius r2o) and, if ``near``, whose gap to the node's box exceeds the softening; called with
    constant flags and the node's values in scalars, so that the loop over the lanes
    vectorises."""
    cx, cy, cz, ox, oy, oz = centres
    lx, ly, lz, ux, uy, uz = box
    bits = np.int64(0)
    for t in range(gn):
        dx = tx[t] - cx
        dy = ty[t] - cy
        dz = tz[t] - cz
        r2 = dx * dx + dy * dy + dz * dz
        if rel:
            ok = (ml2 <= tacc[t] * _rpow(r2, npow)) & (
                (abs(tx[t] - ox) >= hl) | (abs(ty[t] - oy) >= hl) | (abs(tz[t] - oz) >= hl))
        else:
            ok = r2 > r2o
        if near:
            h1 = max(th[t], hn)
            ok = ok & (_box_gap2(lx, ly, lz, ux, uy, uz, tx[t], ty[t], tz[t]) > h1 * h1)
        bits |= np.int64(ok) << t
    return bits


@njit(cache=True, parallel=True, error_model="numpy")
def _gravity_pass(gstart, ranks, pos, mass, hs, start, end, child, node_lo, node_hi, node_hmax,
                  node_mass, node_com, node_quad, ropen2, quad, G, acc, phi, rel, tacc, node_ml2,
                  node_ctr, node_half, npow, rs):
    """One walk per group of targets (ranks[gstart[g]:gstart[g+1]], tree order).

    With a split scale rs > 0 the walk sums only the short-range kernel (split_terms), and a
    node whose box lies beyond r_cut = CUTOFF rs of a target contributes nothing to it, unless
    it is within their softening: the mesh's long-range part is not softened, so every pair
    inside the softening must be summed here (spline minus long-range kernel), even where the
    softening is wider than r_cut.

    A node is accepted for target t if |x_t - com| > l/theta + delta (ropen2) -- or, with ``rel``,
    if M l^2 <= tacc_t |x_t - com|^4 (tacc = alpha |a_old| / G per target, in the order of the
    ranks; node_ml2 = M l^2) and x_t lies outside the cube of half-side node_half about the box
    centre node_ctr -- and the gap between
    x_t and the node's box exceeds max(h_t, node_hmax), so that every pair in it is Newtonian;
    otherwise it is opened (a leaf: summed directly, softened with max(h_t, h_j)). The group
    decides for all its members at once where its bounding box allows (all accept / all open) and
    per target elsewhere, carrying a bit mask of the members still walking. Accepted nodes and
    opened leaves go to two lists (with their masks), evaluated in list order into separate
    accumulators: each target thus receives exactly the terms of its own walk in the same order,
    and its result does not depend on which other particles are targets."""
    ng = gstart.shape[0] - 1
    for g in prange(ng):
        a0 = gstart[g]
        gn = gstart[g + 1] - a0
        gp = _padded(gn)  # the lane tests run over whole vectors too (lanes past gn: target 0's)
        tx = np.empty(gp)
        ty = np.empty(gp)
        tz = np.empty(gp)
        th = np.empty(gp)
        ta = np.empty(gp if rel else 0)
        tself = np.empty(gp, np.int64)
        mx = np.zeros(gn)
        my = np.zeros(gn)
        mz = np.zeros(gn)
        mp = np.zeros(gn)
        px = np.zeros(gn)
        py = np.zeros(gn)
        pz = np.zeros(gn)
        pp = np.zeros(gn)
        soft = np.empty(gp, np.bool_)
        work = np.empty((8, gp))  # the compacted lanes (_gather)
        iwork = np.empty((2, gp), np.int64)
        blo = np.empty(3)
        bhi = np.empty(3)
        hg = 0.0
        for t in range(gp):
            i = ranks[a0 + (t if t < gn else 0)]
            tself[t] = i
            tx[t] = pos[i, 0]
            ty[t] = pos[i, 1]
            tz[t] = pos[i, 2]
            th[t] = hs[i]
            hg = max(hg, hs[i])
        tamin = np.inf
        tamax = 0.0
        if rel:
            for t in range(gp):
                ta[t] = tacc[a0 + (t if t < gn else 0)]
                tamin = min(tamin, ta[t])
                tamax = max(tamax, ta[t])
        blo[0] = tx.min()
        blo[1] = ty.min()
        blo[2] = tz.min()
        bhi[0] = tx.max()
        bhi[1] = ty.max()
        bhi[2] = tz.max()
        full = (np.int64(1) << gn) - 1
        mnodes = np.empty(LIST_CAP, np.int64)
        mmasks = np.empty(LIST_CAP, np.int64)
        lnodes = np.empty(LIST_CAP, np.int64)
        lmasks = np.empty(LIST_CAP, np.int64)
        nm = 0
        nl = 0
        stack = np.empty(STACK, np.int64)
        mstack = np.empty(STACK, np.int64)
        stack[0] = 0
        mstack[0] = full
        sp = 1
        rcut2 = (CUTOFF * rs) ** 2
        while sp > 0:
            sp -= 1
            nd = stack[sp]
            msk = mstack[sp]
            hn = node_hmax[nd]
            if rs > 0.0:  # drop the targets beyond r_cut (and the softening) of the node's box
                near2 = 0.0
                far2 = 0.0
                for k in range(3):
                    d = max(node_lo[nd, k] - bhi[k], blo[k] - node_hi[nd, k], 0.0)
                    near2 += d * d
                    d = max(node_lo[nd, k] - blo[k], bhi[k] - node_hi[nd, k], 0.0)
                    far2 += d * d
                if near2 > max(rcut2, max(hg, hn) ** 2):
                    continue
                if far2 > rcut2:
                    box = (node_lo[nd, 0], node_lo[nd, 1], node_lo[nd, 2], node_hi[nd, 0],
                           node_hi[nd, 1], node_hi[nd, 2])
                    msk &= _lane_reach(gp, tx, ty, tz, th, box, hn, rcut2)
                    if msk == 0:
                        continue
            r2o = ropen2[nd]
            # the whole group: nearest/farthest point of its box from the com, box-box gap
            dmin2 = 0.0
            dmax2 = 0.0
            gap2 = 0.0
            for k in range(3):
                c = node_com[nd, k]
                d = max(blo[k] - c, c - bhi[k], 0.0)
                dmin2 += d * d
                d = max(abs(c - blo[k]), abs(c - bhi[k]))
                dmax2 += d * d
                d = max(node_lo[nd, k] - bhi[k], blo[k] - node_hi[nd, k], 0.0)
                gap2 += d * d
            hh = max(hg, hn)
            rest = msk
            acc_msk = 0
            ml2 = 0.0
            hl = 0.0
            if rel:
                # all accept: the nearest target at the smallest tolerance accepts, and on some
                # axis the group's box lies outside the safeguard cube; none can: the farthest
                # at the largest tolerance does not (the per-target tests are monotone in both)
                ml2 = node_ml2[nd]
                hl = node_half[nd]
                out_g = False
                for k in range(3):
                    c = node_ctr[nd, k]
                    if max(blo[k] - c, c - bhi[k], 0.0) >= hl:
                        out_g = True
                all_ok = out_g and ml2 <= tamin * _rpow(dmin2, npow)
                some_ok = ml2 <= tamax * _rpow(dmax2, npow)
            else:
                all_ok = dmin2 > r2o
                some_ok = dmax2 > r2o
            if all_ok and gap2 > hh * hh:
                rest = 0
                acc_msk = msk
            elif some_ok:  # per target, in one vectorised pass over the lanes
                near = gap2 <= hh * hh  # some pair may be softened: test each target's gap
                box = (node_lo[nd, 0], node_lo[nd, 1], node_lo[nd, 2], node_hi[nd, 0],
                       node_hi[nd, 1], node_hi[nd, 2])
                centres = (node_com[nd, 0], node_com[nd, 1], node_com[nd, 2], node_ctr[nd, 0],
                           node_ctr[nd, 1], node_ctr[nd, 2])
                if rel and near:
                    acc_msk = _lane_tests(gp, tx, ty, tz, th, ta, centres, box, ml2, hl, npow,
                                          r2o, hn, True, True)
                elif rel:
                    acc_msk = _lane_tests(gp, tx, ty, tz, th, ta, centres, box, ml2, hl, npow,
                                          r2o, hn, True, False)
                elif near:
                    acc_msk = _lane_tests(gp, tx, ty, tz, th, ta, centres, box, ml2, hl, npow,
                                          r2o, hn, False, True)
                else:
                    acc_msk = _lane_tests(gp, tx, ty, tz, th, ta, centres, box, ml2, hl, npow,
                                          r2o, hn, False, False)
                acc_msk &= msk
                rest = msk & ~acc_msk
            if acc_msk != 0:
                mnodes[nm] = nd
                mmasks[nm] = acc_msk
                nm += 1
                if nm == LIST_CAP:
                    _flush_nodes(mnodes, mmasks, nm, gn, tx, ty, tz, th, tself, node_mass,
                                 node_com, node_quad, quad, rs, work, iwork, mx, my, mz, mp)
                    nm = 0
            if rest == 0:
                continue
            c = child[nd]
            if c >= 0:
                stack[sp] = c + 1
                mstack[sp] = rest
                stack[sp + 1] = c
                mstack[sp + 1] = rest
                sp += 2
            else:
                lnodes[nl] = nd
                lmasks[nl] = rest
                nl += 1
                if nl == LIST_CAP:
                    _flush_leaves(lnodes, lmasks, nl, gn, tx, ty, tz, th, tself, pos, mass,
                                  hs, start, end, rs, work, iwork, soft, px, py, pz, pp)
                    nl = 0
        _flush_nodes(mnodes, mmasks, nm, gn, tx, ty, tz, th, tself, node_mass, node_com,
                     node_quad, quad, rs, work, iwork, mx, my, mz, mp)
        _flush_leaves(lnodes, lmasks, nl, gn, tx, ty, tz, th, tself, pos, mass, hs, start, end,
                      rs, work, iwork, soft, px, py, pz, pp)
        for t in range(gn):
            acc[a0 + t, 0] = G * (mx[t] + px[t])
            acc[a0 + t, 1] = G * (my[t] + py[t])
            acc[a0 + t, 2] = G * (mz[t] + pz[t])
            phi[a0 + t] = G * (mp[t] + pp[t])


# -- the public interface -----------------------------------------------------------------------
class GravityTree:
    """The gravity tree over all particles (gas and dark matter together) of an isolated domain.

    ``build(pos, mass, eps)`` sorts the particles along a Morton curve into the binary radix tree
    of solver/tree.py (its own copy: the caller's arrays are not reordered) and computes the node
    moments; ``refit(pos)`` recomputes bounding boxes, centres of mass, quadrupoles and largest
    softenings for moved particles with the same topology (and optionally new masses or
    softenings). ``eps`` is the Plummer-equivalent softening per particle.
    """

    def __init__(self, leaf_size=LEAF_SIZE, group_size=GROUP_SIZE, quadrupole=True):
        if not 1 <= group_size <= 63:
            raise ValueError("group_size must be in 1..63")
        self.leaf_size = leaf_size
        self.group_size = group_size
        self.quadrupole = quadrupole
        self.n = 0

    def build(self, pos, mass, eps):
        """Sort, build the nodes and compute their moments (eps: Plummer-equivalent softening)."""
        pos = np.ascontiguousarray(pos, dtype=np.float64)
        n = pos.shape[0]
        if n == 0 or pos.ndim != 2 or pos.shape[1] != 3:
            raise ValueError(f"positions must be (N > 0, 3), got {pos.shape}")
        lo = pos.min(axis=0)
        size = pos.max(axis=0) - lo
        keys = morton_keys(pos, 3, lo, size)
        self.order = np.argsort(keys, kind="stable")
        self.rank = np.empty(n, np.int64)
        self.rank[self.order] = np.arange(n)
        self.start, self.end, self.child = build_nodes(keys[self.order], self.leaf_size)
        self._gnode = {}  # group nodes by their particle cap
        nn = self.start.shape[0]
        self.node_lo = np.empty((nn, 3))
        self.node_hi = np.empty((nn, 3))
        self.node_hmax = np.empty(nn)
        self.node_mass = np.empty(nn)
        self.node_com = np.empty((nn, 3))
        self.node_quad = np.zeros((nn, 7))
        self.ropen2 = np.empty(nn)
        self.node_ml2 = np.empty(nn)
        self.node_ctr = np.empty((nn, 3))
        self.node_half = np.empty(nn)
        self.n = n
        self.pos = np.empty((n, 3))  # the positions in tree order, refilled by every refit
        self.refit(pos, mass, eps)

    def refit(self, pos, mass=None, eps=None):
        """Node boxes and moments for new positions (and masses/softenings if given)."""
        if pos.shape[0] != self.n:
            raise ValueError(f"refit with {pos.shape[0]} particles, tree built for {self.n}")
        permute_rows(np.ascontiguousarray(pos, dtype=np.float64), self.order, self.pos)
        if mass is not None:
            self.mass = np.ascontiguousarray(np.asarray(mass, np.float64)[self.order])
        if eps is not None:
            self.hs = SUPPORT * np.ascontiguousarray(np.asarray(eps, np.float64)[self.order])
        refit(self.pos, self.hs, self.start, self.end, self.child, self.node_lo, self.node_hi,
              self.node_hmax)
        multipoles(self.pos, self.mass, self.start, self.end, self.child, self.node_mass,
                   self.node_com, self.node_quad, self.quadrupole)
        self._theta = None
        self._relative = None  # the order node_ml2 holds (None: stale, as node_ctr, node_half)

    def field(self, targets=None, theta=THETA, quadrupole=None, G=1.0, a_old=None, alpha=ALPHA,
              split=0.0):
        """(acc (nt, 3), phi (nt,)) of the particles ``targets`` (indices into the arrays given to
        build/refit; None: all), from all the other particles; with ``split`` = r_s > 0 only the
        short-range part erfc(r / 2 r_s) of TreePM (pm.MeshGravity gives the rest).

        Without ``a_old``: the geometric criterion |x - com| > l/theta + delta. With ``a_old``
        (per target, in the order of ``targets``: |a| of the previous step, shape (nt,), or the
        vectors, (nt, 3)): GADGET-2's relative criterion G M l^2 / r^4 <= alpha |a_old| with its
        safeguard (theta is then not used). Either way a node is also opened unless all its pairs
        with the target are Newtonian."""
        if quadrupole is None:
            quadrupole = self.quadrupole
        if quadrupole and not self.quadrupole:
            raise ValueError("quadrupole forces need a tree built with quadrupole=True")
        if targets is None:
            targets = np.arange(self.n)
        targets = np.asarray(targets, np.int64)
        rel = a_old is not None
        if rel:
            a_old = np.asarray(a_old, np.float64)
            if a_old.ndim == 2:
                a_old = np.sqrt(np.sum(a_old * a_old, axis=1))
            if a_old.shape != targets.shape:
                raise ValueError(f"a_old has shape {a_old.shape}, targets {targets.shape}")
            order = 3 if quadrupole else 2
            if self._relative != order:
                _relative_nodes(self.node_lo, self.node_hi, self.node_mass, order,
                                self.node_ml2, self.node_ctr, self.node_half)
                self._relative = order
        elif theta != self._theta:
            _opening_radii(self.node_lo, self.node_hi, self.node_com, theta, self.ropen2)
            self._theta = theta
        r = self.rank[targets]
        srt = np.argsort(r, kind="stable")
        ranks = r[srt]
        tacc = ((alpha / float(G)) * a_old[srt]) ** 2 if rel else np.empty(0)
        # a group shares one walk: the targets of one node holding about group_size/2 of them on
        # average (sparse active sets: larger nodes, their members walking together as far as
        # the group's box allows), but of at most 4 group_size particles: wider groups of sparse
        # targets decide per target nearly everywhere (measured: 1% active, 0.6x the cost)
        cap = 0.5 * self.group_size * self.n / max(len(targets), 1)
        cap = max(self.group_size, 1 << int(np.round(np.log2(max(cap, 1.0)))))  # a few sizes
        cap = min(cap, 4 * self.group_size)
        if cap not in self._gnode:
            self._gnode[cap] = _group_nodes(self.start, self.end, self.child, self.n, cap)
        gstart = _groups(ranks, self._gnode[cap], self.group_size)
        nt = targets.shape[0]
        acc_s = np.empty((nt, 3))
        phi_s = np.empty(nt)
        # groups differ in cost by orders of magnitude (core against halo): hand them out one at
        # a time (set here, not inside the njit function, where the context cannot be cached)
        old = numba.set_parallel_chunksize(1)
        try:
            _gravity_pass(gstart, ranks, self.pos, self.mass, self.hs, self.start, self.end,
                          self.child, self.node_lo, self.node_hi, self.node_hmax, self.node_mass,
                          self.node_com, self.node_quad, self.ropen2, quadrupole, float(G),
                          acc_s, phi_s, rel, tacc, self.node_ml2, self.node_ctr, self.node_half,
                          self._relative + 2 if rel else 0, float(split))
        finally:
            numba.set_parallel_chunksize(old)
        acc = np.empty_like(acc_s)
        phi = np.empty_like(phi_s)
        acc[srt] = acc_s
        phi[srt] = phi_s
        return acc, phi


def accelerations(tree, targets=None, **kwargs):
    """Gravitational accelerations (nt, 3) of ``targets`` (see GravityTree.field)."""
    return tree.field(targets, **kwargs)[0]


def potential(tree, targets=None, **kwargs):
    """Gravitational potentials (nt,) of ``targets`` (self-interaction excluded)."""
    return tree.field(targets, **kwargs)[1]


@njit(cache=True, parallel=True)
def _direct(targets, pos, mass, hs, G, acc, phi):
    n = pos.shape[0]
    for t in prange(targets.shape[0]):
        i = targets[t]
        ax = 0.0
        ay = 0.0
        az = 0.0
        p = 0.0
        for j in range(n):
            if j == i:
                continue
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dz = pos[i, 2] - pos[j, 2]
            fac, pot = spline_pair(dx * dx + dy * dy + dz * dz, max(hs[i], hs[j]))
            ax -= mass[j] * fac * dx
            ay -= mass[j] * fac * dy
            az -= mass[j] * fac * dz
            p -= mass[j] * pot
        acc[t, 0] = G * ax
        acc[t, 1] = G * ay
        acc[t, 2] = G * az
        phi[t] = G * p


def direct_summation(pos, mass, eps, targets=None, G=1.0):
    """O(N^2) reference: (acc, phi) of ``targets`` with the same softening as the tree."""
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    if targets is None:
        targets = np.arange(pos.shape[0])
    targets = np.asarray(targets, np.int64)
    acc = np.empty((targets.shape[0], 3))
    phi = np.empty(targets.shape[0])
    _direct(targets, pos, np.asarray(mass, np.float64), SUPPORT * np.asarray(eps, np.float64),
            float(G), acc, phi)
    return acc, phi


def gravity_timestep(acc, eps, eta=ETA):
    """GADGET-2 criterion dt = sqrt(2 eta eps / |a|) per particle (inf where a = 0)."""
    a = np.sqrt(np.sum(np.asarray(acc) ** 2, axis=-1))
    with np.errstate(divide="ignore"):
        return np.sqrt(2.0 * eta * np.asarray(eps) / a)


def potential_energy(mass, phi):
    """Total potential energy 1/2 sum_i m_i phi_i (phi of all particles, self excluded)."""
    return 0.5 * float(np.dot(mass, phi))
