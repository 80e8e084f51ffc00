"""One spatial tree for neighbour search (and, later, gravity multipoles).

A binary radix tree over particles sorted along a Morton (Z-order) curve (Karras 2012 style): a node
covers a contiguous range of the sorted particles and splits at the highest bit in which the Morton
keys of its first and last particle differ, so the tree adapts to any density contrast (it is not a
uniform cell grid); nodes hold the tight bounding box of their particles and the largest search
radius inside them. Nodes are numbered so that children follow their parent, which makes bottom-up
passes (refit, multipoles) a reverse loop.

Written here rather than taken from scipy.spatial.cKDTree because the SPH loops need (i) the
symmetric criterion r < max(R_i, R_j) with per-particle radii, (ii) periodic boxes in 1, 2 and 3D
with a cheap refit between rebuilds under individual timesteps, and (iii) the same nodes for the
gravity multipoles later; and the walk has to run inside numba-parallel loops.

Periodic boxes use the minimum image; search radii must stay below half the box.
"""
import numpy as np
from numba import njit, prange

LEAF_SIZE = 12
CHUNK = 128  # targets per parallel work item
STACK = 256


@njit(cache=True)
def morton_keys(pos, ndim, lo, size):
    n = pos.shape[0]
    bits = min(63 // ndim, 52)
    scale = float(1 << bits)
    keys = np.empty(n, np.int64)
    for i in range(n):
        key = 0
        for k in range(ndim):
            s = (pos[i, k] - lo[k]) / size[k] if size[k] > 0 else 0.0
            s = min(max(s, 0.0), 1.0 - 1e-16)
            ix = np.int64(s * scale)
            for b in range(bits):
                key |= ((ix >> b) & 1) << (b * ndim + k)
        keys[i] = key
    return keys


@njit(cache=True)
def _highest_bit(x):
    b = -1
    while x > 0:
        x >>= 1
        b += 1
    return b


@njit(cache=True)
def build_nodes(keys, leaf_size):
    """Nodes of the radix tree over sorted keys: (start, end, child) with child[n] = -1 for leaves."""
    n = keys.shape[0]
    maxn = 2 * n + 1
    start = np.empty(maxn, np.int64)
    end = np.empty(maxn, np.int64)
    child = np.full(maxn, -1, np.int64)  # index of the left child; right child = left + 1
    start[0] = 0
    end[0] = n
    count = 1
    stack = np.empty(STACK, np.int64)
    sp = 0
    stack[sp] = 0
    sp += 1
    while sp > 0:
        sp -= 1
        nd = stack[sp]
        s = start[nd]
        e = end[nd]
        if e - s <= leaf_size:
            continue
        x = keys[s] ^ keys[e - 1]
        if x == 0:
            m = (s + e) // 2
        else:
            b = _highest_bit(x)
            lo_i = s
            hi_i = e - 1  # keys[hi_i] has bit b set, keys[s] has not
            while hi_i - lo_i > 1:
                mid = (lo_i + hi_i) // 2
                if (keys[mid] >> b) & 1:
                    hi_i = mid
                else:
                    lo_i = mid
            m = hi_i
        left = count
        count += 2
        child[nd] = left
        start[left] = s
        end[left] = m
        start[left + 1] = m
        end[left + 1] = e
        stack[sp] = left + 1
        stack[sp + 1] = left
        sp += 2
    return start[:count].copy(), end[:count].copy(), child[:count].copy()


@njit(cache=True, parallel=True)
def refit(pos, radius, start, end, child, node_lo, node_hi, node_rmax):
    """Bounding boxes and largest search radius of every node, leaves first then bottom-up."""
    nn = start.shape[0]
    for nd in prange(nn):
        if child[nd] < 0:
            for k in range(3):
                node_lo[nd, k] = np.inf
                node_hi[nd, k] = -np.inf
            rmax = 0.0
            for i in range(start[nd], end[nd]):
                for k in range(3):
                    node_lo[nd, k] = min(node_lo[nd, k], pos[i, k])
                    node_hi[nd, k] = max(node_hi[nd, k], pos[i, k])
                rmax = max(rmax, radius[i])
            node_rmax[nd] = rmax
    for nd in range(nn - 1, -1, -1):
        c = child[nd]
        if c >= 0:
            for k in range(3):
                node_lo[nd, k] = min(node_lo[c, k], node_lo[c + 1, k])
                node_hi[nd, k] = max(node_hi[c, k], node_hi[c + 1, k])
            node_rmax[nd] = max(node_rmax[c], node_rmax[c + 1])


@njit(cache=True, inline="always")
def min_image(dx, size, periodic):
    if periodic:
        return dx - size * np.floor(dx / size + 0.5)
    return dx


@njit(cache=True, inline="always")
def _gap2(x, lo, hi, size, periodic):
    d2 = 0.0
    for k in range(3):
        if periodic[k]:
            c = 0.5 * (lo[k] + hi[k])
            g = abs(min_image(x[k] - c, size[k], True)) - 0.5 * (hi[k] - lo[k])
        else:
            g = max(lo[k] - x[k], x[k] - hi[k])
        if g > 0.0:
            d2 += g * g
    return d2


@njit(cache=True)
def _walk(i, pos, radius, start, end, child, node_lo, node_hi, node_rmax, size, periodic,
          stack, out, offset, limit):
    """Count all j != i with r_ij < max(R_i, R_j), storing the first ``limit`` at out[offset:]."""
    xi = pos[i]
    ri = radius[i]
    n = 0
    sp = 0
    stack[sp] = 0
    sp += 1
    while sp > 0:
        sp -= 1
        nd = stack[sp]
        rr = max(ri, node_rmax[nd])
        if _gap2(xi, node_lo[nd], node_hi[nd], size, periodic) >= rr * rr:
            continue
        c = child[nd]
        if c >= 0:
            stack[sp] = c
            stack[sp + 1] = c + 1
            sp += 2
            continue
        for j in range(start[nd], end[nd]):
            if j == i:
                continue
            r2 = 0.0
            for k in range(3):
                dx = min_image(xi[k] - pos[j, k], size[k], periodic[k])
                r2 += dx * dx
            rj = max(ri, radius[j])
            if r2 < rj * rj:
                if n < limit:
                    out[offset + n] = j
                n += 1
    return n


@njit(cache=True, parallel=True)
def _neighbour_pass(targets, pos, radius, start, end, child, node_lo, node_hi, node_rmax, size,
                    periodic, region, out):
    """One walk per target; chunk c writes into out[c*region:(c+1)*region]. Returns offsets,
    counts and whether each chunk fitted (a chunk that did not is redone with a larger region)."""
    nt = targets.shape[0]
    counts = np.zeros(nt, np.int64)
    offsets = np.zeros(nt, np.int64)
    nchunk = (nt + CHUNK - 1) // CHUNK
    fitted = np.ones(nchunk, np.bool_)
    for c in prange(nchunk):
        stack = np.empty(STACK, np.int64)
        base = c * region
        used = 0
        for t in range(c * CHUNK, min(nt, (c + 1) * CHUNK)):
            n = _walk(targets[t], pos, radius, start, end, child, node_lo, node_hi, node_rmax,
                      size, periodic, stack, out, base + used, region - used)
            if n > region - used:
                fitted[c] = False
                break
            offsets[t] = base + used
            counts[t] = n
            used += n
    return offsets, counts, fitted


class Tree:
    """Radix tree over the particle positions of a box.

    ``box_lo``/``box_size`` (3,) and ``periodic`` (3,) describe the domain; in 1D/2D the unused
    coordinates are zero and not periodic. After ``build`` the caller must reorder every particle
    array by ``order`` (particles are stored along the Morton curve, which keeps neighbours close
    in memory).
    """

    def __init__(self, ndim, box_lo, box_size, periodic):
        self.ndim = ndim
        self.box_lo = np.asarray(box_lo, float)
        self.box_size = np.asarray(box_size, float)
        self.periodic = np.asarray(periodic, np.bool_)
        self.per_target = 64  # list entries reserved per target (grows on overflow)

    def build(self, pos, radius):
        """Sort along the Morton curve; returns the permutation ``order`` (apply it to the particles)."""
        lo = self.box_lo.copy()
        size = self.box_size.copy()
        for k in range(self.ndim):
            if not self.periodic[k]:
                lo[k] = pos[:, k].min()
                size[k] = pos[:, k].max() - lo[k]
        keys = morton_keys(pos, self.ndim, lo, size)
        order = np.argsort(keys, kind="stable")
        self.start, self.end, self.child = build_nodes(keys[order], LEAF_SIZE)
        nn = self.start.shape[0]
        self.node_lo = np.empty((nn, 3))
        self.node_hi = np.empty((nn, 3))
        self.node_rmax = np.empty(nn)
        return order

    def refit(self, pos, radius):
        """Recompute boxes and radii for moved particles (same order, same topology)."""
        refit(pos, radius, self.start, self.end, self.child, self.node_lo, self.node_hi,
              self.node_rmax)

    def neighbours(self, targets, pos, radius):
        """Symmetric neighbour lists: j != i with r_ij < max(R_i, R_j) for each target i.

        Returns (offsets, counts, list): the neighbours of targets[t] are
        list[offsets[t]:offsets[t] + counts[t]]. Each chunk of targets owns a region of the list
        sized from the largest mean count seen so far, so one walk per target suffices; a chunk
        that overflows makes the pass repeat with larger regions.
        """
        nchunk = (targets.shape[0] + CHUNK - 1) // CHUNK
        while True:
            region = CHUNK * self.per_target
            out = np.empty(nchunk * region, np.int32)
            offsets, counts, fitted = _neighbour_pass(
                targets, pos, radius, self.start, self.end, self.child, self.node_lo,
                self.node_hi, self.node_rmax, self.box_size, self.periodic, region, out)
            if fitted.all():
                return offsets, counts, out
            self.per_target *= 2


@njit(cache=True, parallel=True)
def multipoles(pos, mass, start, end, child, node_mass, node_com, node_quad, quadrupole):
    """Mass, centre of mass and (if ``quadrupole``) the second moments of every node, leaves
    first then bottom-up (the gravity counterpart of ``refit``; same nodes, same order).

    node_quad[nd, :6] = sum_j m_j (3 s_k s_l - |s|^2 delta_kl) about the node's centre of mass,
    the traceless quadrupole as (xx, yy, zz, xy, xz, yz), and node_quad[nd, 6] = sum_j m_j |s|^2,
    its trace (which a Newtonian field does not feel, a split kernel does); children are shifted
    to the parent's centre by the parallel-axis terms m (3 d_k d_l - |d|^2 delta_kl) and m |d|^2.
    Massless nodes get their first particle as centre.
    """
    nn = start.shape[0]
    for nd in prange(nn):
        if child[nd] < 0:
            m = 0.0
            cx = 0.0
            cy = 0.0
            cz = 0.0
            for i in range(start[nd], end[nd]):
                m += mass[i]
                cx += mass[i] * pos[i, 0]
                cy += mass[i] * pos[i, 1]
                cz += mass[i] * pos[i, 2]
            if m > 0.0:
                cx /= m
                cy /= m
                cz /= m
            else:
                cx = pos[start[nd], 0]
                cy = pos[start[nd], 1]
                cz = pos[start[nd], 2]
            node_mass[nd] = m
            node_com[nd, 0] = cx
            node_com[nd, 1] = cy
            node_com[nd, 2] = cz
            if quadrupole:
                q = np.zeros(7)
                for i in range(start[nd], end[nd]):
                    _add_quad(q, mass[i], pos[i, 0] - cx, pos[i, 1] - cy, pos[i, 2] - cz)
                node_quad[nd, :] = q
    for nd in range(nn - 1, -1, -1):
        c = child[nd]
        if c >= 0:
            m = node_mass[c] + node_mass[c + 1]
            node_mass[nd] = m
            for k in range(3):
                if m > 0.0:
                    node_com[nd, k] = (node_mass[c] * node_com[c, k] +
                                       node_mass[c + 1] * node_com[c + 1, k]) / m
                else:
                    node_com[nd, k] = node_com[c, k]
            if quadrupole:
                for k in range(7):
                    node_quad[nd, k] = node_quad[c, k] + node_quad[c + 1, k]
                for cc in (c, c + 1):
                    _add_quad(node_quad[nd], node_mass[cc], node_com[cc, 0] - node_com[nd, 0],
                              node_com[cc, 1] - node_com[nd, 1], node_com[cc, 2] - node_com[nd, 2])


@njit(cache=True, inline="always")
def _add_quad(q, m, dx, dy, dz):
    r2 = dx * dx + dy * dy + dz * dz
    q[0] += m * (3.0 * dx * dx - r2)
    q[1] += m * (3.0 * dy * dy - r2)
    q[2] += m * (3.0 * dz * dz - r2)
    q[3] += m * 3.0 * dx * dy
    q[4] += m * 3.0 * dx * dz
    q[5] += m * 3.0 * dy * dz
    q[6] += m * r2
