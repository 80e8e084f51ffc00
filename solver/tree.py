"""One spatial tree for neighbour search (its nodes and refit also serve the gravity tree).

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

Neighbour search (``Tree.neighbours``): the targets inside one group node (the highest node of at
most GROUP_SIZE = 96 particles) walk the tree once, for their bounding box (``_group_leaves``);
the particles of the leaves found are copied once into contiguous buffers (``_gather``), and each
target then scans those, skipping a leaf by the same test as a walk of its own (``_scan``), so
the lists are the ones a walk per target gives, in the same order. Node data are packed one cache
line per node (``pack_nodes``). A leaf of 12 particles was the fastest of 6-24 on the 3D
Orszag-Tang slab. Groups of 96 rather than one leaf, the gathered candidates and a plain gap test
per leaf took the lists from 2.6 to 1.25 us per particle on a 3D glass (75 entries) and from 4.0
to 2.4 us on the gas of the laptop high-resolution cluster at z = 0 (106 entries), 2 threads
(benchmarks/SPH.md).
"""
import numpy as np
from numba import njit, prange

LEAF_SIZE = 12
GROUP_SIZE = 96  # particles at most in the node whose targets share a walk
CHUNK = 128  # targets per parallel work item
STACK = 256


@njit(cache=True, parallel=True)
def morton_keys(pos, ndim, lo, size):
    """Z-order keys of the positions in the box [lo, lo + size]: the bits of the scaled
    coordinates interleaved, 63 // ndim bits per axis (at most 52)."""
    n = pos.shape[0]
    bits = min(63 // ndim, 52)
    scale = float(1 << bits)
    keys = np.empty(n, np.int64)
    for i in prange(n):
        key = 0
        for k in range(ndim):
            s = (pos[i, k] - lo[k]) / size[k] if size[k] > 0 else 0.0
            s = min(max(s, 0.0), 1.0 - 1e-16)
            ix = np.int64(s * scale)
            for b in range(bits):
                key |= ((ix >> b) & 1) << (b * ndim + k)
        keys[i] = key
    return keys


@njit(cache=True, parallel=True)
def permute_rows(a, order, out):
    """out[i] = a[order[i]] for i < len(order), a[i] beyond: rows of 2D views, in parallel, into
    arrays the caller allocated (numpy's a[order] of (N, 3) rows cost 17 ms at 640,640
    particles, this 2-3 ms; arrays allocated by numba here made the later neighbour search
    slower: benchmarks/SPH.md, "The SPH sort")."""
    k = order.shape[0]
    for i in prange(a.shape[0]):
        src = order[i] if i < k else np.int64(i)  # (i is unsigned in a prange)
        for c in range(a.shape[1]):
            out[i, c] = a[src, c]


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
    """dx - size round(dx/size) where periodic, the division taken only where |dx| > size/2 (a
    division per pair and axis was the largest cost of the neighbour search)."""
    if periodic and (dx > 0.5 * size or dx < -0.5 * size):
        return dx - size * np.floor(dx / size + 0.5)
    return dx


@njit(cache=True, inline="always")
def _gap2(x0, x1, x2, nodes, nd, size, periodic):
    """Squared gap between the point x and the box of packed node nd (zero inside)."""
    d2 = 0.0
    for k in range(3):
        x = x0 if k == 0 else (x1 if k == 1 else x2)
        lo = nodes[nd, k]
        hi = nodes[nd, 3 + k]
        if periodic[k]:
            c = 0.5 * (lo + hi)
            g = abs(min_image(x - c, size[k], True)) - 0.5 * (hi - lo)
        else:
            g = max(lo - x, x - hi)
        if g > 0.0:
            d2 += g * g
    return d2


@njit(cache=True, inline="always")
def _box_gap2(lo_a, hi_a, nodes, nd, size, periodic):
    """Squared gap between the box [lo_a, hi_a] and the box of packed node nd (zero where they
    overlap), minimum image where periodic."""
    d2 = 0.0
    for k in range(3):
        lo = nodes[nd, k]
        hi = nodes[nd, 3 + k]
        if periodic[k]:
            dc = min_image(0.5 * (lo_a[k] + hi_a[k] - lo - hi), size[k], True)
            g = abs(dc) - 0.5 * (hi_a[k] - lo_a[k] + hi - lo)
        else:
            g = max(lo - hi_a[k], lo_a[k] - hi)
        if g > 0.0:
            d2 += g * g
    return d2


@njit(cache=True, parallel=True)
def pack_nodes(child, node_lo, node_hi, node_rmax, nodes):
    """nodes[nd] = (lo, hi, largest radius, child) of each node: one 64-byte record, so that a
    walk's visit of a node is one cache line. The walk is bound by the latency of its loads,
    not by arithmetic: reading four separate arrays, a node visit cost 65 ns on the 3D
    Orszag-Tang slab (200 visits per group walk)."""
    for nd in prange(child.shape[0]):
        for k in range(3):
            nodes[nd, k] = node_lo[nd, k]
            nodes[nd, 3 + k] = node_hi[nd, k]
        nodes[nd, 6] = node_rmax[nd]
        nodes[nd, 7] = child[nd]


@njit(cache=True)
def _group_leaves(lo, hi, rg, nodes, size, periodic, stack, leaves):
    """Leaves that may hold a neighbour of any point of the box [lo, hi] with search radius up
    to rg, in the walk's depth-first order (right child first). Returns (leaves, count); the
    buffer grows when full."""
    n = 0
    sp = 1
    stack[0] = 0
    while sp > 0:
        sp -= 1
        nd = stack[sp]
        rr = max(rg, nodes[nd, 6])
        if _box_gap2(lo, hi, nodes, nd, size, periodic) >= rr * rr:
            continue
        c = np.int64(nodes[nd, 7])
        if c >= 0:
            stack[sp] = c
            stack[sp + 1] = c + 1
            sp += 2
            continue
        if n == leaves.shape[0]:
            grown = np.empty(2 * n, np.int64)
            grown[:n] = leaves
            leaves = grown
        leaves[n] = nd
        n += 1
    return leaves, n


@njit(cache=True, inline="always")
def _gather(lo, hi, rg, leaves, nleaves, pos, radius, start, end, nodes, size, periodic, seg,
            whole, box, shift, bx, by, bz, br, bj):
    """The candidates of a group, copied leaf after leaf into bx, by, bz, br, bj (positions,
    radii, indices; seg[a] is where leaf a starts, box[a] its (lo, hi)). Where periodic, a
    leaf's positions and box move to their image nearest the group's box, exact where the half
    widths of the two boxes plus the search radius stay below half the box; a leaf for which
    they do not keeps its positions and is flagged (whole[a] = False) for a minimum image per
    pair."""
    m = 0
    for a in range(nleaves):
        nd = leaves[a]
        seg[a] = m
        rr = max(rg, nodes[nd, 6])
        whole[a] = True
        for k in range(3):
            shift[k] = 0.0
            if periodic[k]:
                lo_l = nodes[nd, k]
                hi_l = nodes[nd, 3 + k]
                if 0.5 * (hi[k] - lo[k] + hi_l - lo_l) + rr >= 0.5 * size[k]:
                    whole[a] = False
                d = 0.5 * (lo[k] + hi[k] - lo_l - hi_l)  # group centre - leaf centre
                shift[k] = d - min_image(d, size[k], True)  # a multiple of the box size
        if not whole[a]:
            shift[:] = 0.0
        for k in range(3):
            box[a, k] = nodes[nd, k] + shift[k]
            box[a, 3 + k] = nodes[nd, 3 + k] + shift[k]
        for j in range(start[nd], end[nd]):
            bx[m] = pos[j, 0] + shift[0]
            by[m] = pos[j, 1] + shift[1]
            bz[m] = pos[j, 2] + shift[2]
            br[m] = radius[j]
            bj[m] = j
            m += 1
    seg[nleaves] = m


@njit(cache=True, inline="always")
def _scan(i, pos, radius, leaves, nleaves, seg, whole, box, bx, by, bz, br, bj, nodes, size,
          periodic, found):
    """Count all j != i with r_ij < max(R_i, R_j) among a group's candidates, storing them in
    found[:count]. A leaf is skipped by the same test as in a walk of its own, so the list
    equals the walk's, in the same order; for a leaf moved to the group's image the test is
    the plain gap to its moved box (the minimum-image gap of ``_gap2``, with a branch per
    axis, cost a third of the search). The test within a leaf is branch-free (each candidate
    is stored, the count advances only for a neighbour): a mispredicted branch per neighbour
    cost more than the stores."""
    ri = radius[i]
    x0, x1, x2 = pos[i, 0], pos[i, 1], pos[i, 2]
    n = 0
    for a in range(nleaves):
        nd = leaves[a]
        rr = max(ri, nodes[nd, 6])
        if whole[a]:
            d2 = 0.0
            for k in range(3):
                x = x0 if k == 0 else (x1 if k == 1 else x2)
                g = max(box[a, k] - x, x - box[a, 3 + k])
                if g > 0.0:
                    d2 += g * g
            if d2 >= rr * rr:
                continue
            for q in range(seg[a], seg[a + 1]):
                d0 = x0 - bx[q]
                d1 = x1 - by[q]
                d2 = x2 - bz[q]
                rj = max(ri, br[q])
                found[n] = bj[q]
                n += (d0 * d0 + d1 * d1 + d2 * d2 < rj * rj) & (bj[q] != i)
        else:
            if _gap2(x0, x1, x2, nodes, nd, size, periodic) >= rr * rr:
                continue
            for q in range(seg[a], seg[a + 1]):
                d0 = min_image(x0 - bx[q], size[0], periodic[0])
                d1 = min_image(x1 - by[q], size[1], periodic[1])
                d2 = min_image(x2 - bz[q], size[2], periodic[2])
                rj = max(ri, br[q])
                found[n] = bj[q]
                n += (d0 * d0 + d1 * d1 + d2 * d2 < rj * rj) & (bj[q] != i)
    return n


@njit(cache=True)
def _chunk_lists(t, t_end, targets, pos, radius, group_of, start, end, nodes, size, periodic,
                 out, base, region, offsets, counts):
    """The lists of targets[t:t_end] into out[base:base + region]; False if they do not fit.
    The targets that share a group node (consecutive in tree order) walk the tree once, for
    their bounding box and largest radius, and their candidates are gathered once; each target
    then scans only those. (A function of its own, not the body of the parallel loop: written
    as that body, with buffers grown in it, its lists overran their buffers; numba may hoist
    the allocations of a prange body out of the loop.)"""
    stack = np.empty(STACK, np.int64)
    leaves = np.empty(256, np.int64)
    seg = np.empty(257, np.int64)
    whole = np.empty(256, np.bool_)
    box = np.empty((256, 6))
    cap = 1024
    bx, by, bz, br = np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap)
    bj = np.empty(cap, np.int64)
    found = np.empty(cap, np.int64)
    lo = np.empty(3)
    hi = np.empty(3)
    shift = np.empty(3)
    used = 0
    while t < t_end:
        g1 = t + 1
        while g1 < t_end and group_of[targets[g1]] == group_of[targets[t]]:
            g1 += 1
        lo[:] = np.inf
        hi[:] = -np.inf
        rg = 0.0
        for u in range(t, g1):
            i = targets[u]
            for k in range(3):
                lo[k] = min(lo[k], pos[i, k])
                hi[k] = max(hi[k], pos[i, k])
            rg = max(rg, radius[i])
        leaves, nleaves = _group_leaves(lo, hi, rg, nodes, size, periodic, stack, leaves)
        if nleaves >= seg.shape[0]:
            seg = np.empty(leaves.shape[0] + 1, np.int64)
            whole = np.empty(leaves.shape[0], np.bool_)
            box = np.empty((leaves.shape[0], 6))
        m = 0
        for a in range(nleaves):
            m += end[leaves[a]] - start[leaves[a]]
        if m > cap:
            cap = 2 * m
            bx, by, bz, br = np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap)
            bj = np.empty(cap, np.int64)
            found = np.empty(cap, np.int64)
        _gather(lo, hi, rg, leaves, nleaves, pos, radius, start, end, nodes, size, periodic,
                seg, whole, box, shift, bx, by, bz, br, bj)
        for u in range(t, g1):
            n = _scan(targets[u], pos, radius, leaves, nleaves, seg, whole, box, bx, by, bz, br,
                      bj, nodes, size, periodic, found)
            if n > region - used:
                return False
            out[base + used:base + used + n] = found[:n]
            offsets[u] = base + used
            counts[u] = n
            used += n
        t = g1
    return True


@njit(cache=True, parallel=True)
def _neighbour_pass(targets, pos, radius, group_of, start, end, nodes, size, periodic, region,
                    out):
    """The lists of every chunk of CHUNK targets (``_chunk_lists``) in parallel; chunk c writes
    into out[c*region:(c+1)*region]. Returns offsets, counts and whether each chunk fitted (a
    chunk that did not is redone with a larger region)."""
    nt = targets.shape[0]
    counts = np.zeros(nt, np.int64)
    offsets = np.zeros(nt, np.int64)
    nchunk = (nt + CHUNK - 1) // CHUNK
    fitted = np.ones(nchunk, np.bool_)
    for c in prange(nchunk):
        fitted[c] = _chunk_lists(c * CHUNK, min(nt, (c + 1) * CHUNK), targets, pos, radius,
                                 group_of, start, end, nodes, size, periodic, out, c * region,
                                 region, offsets, counts)
    return offsets, counts, fitted


@njit(cache=True)
def _group_of(start, end, child, n, group_size):
    """The group node of each particle: the highest node of at most group_size particles (or the
    leaf, if larger) that holds it."""
    group = np.empty(n, np.int64)
    stack = np.empty(STACK, np.int64)
    stack[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        nd = stack[sp]
        if end[nd] - start[nd] <= group_size or child[nd] < 0:
            group[start[nd]:end[nd]] = nd
        else:
            stack[sp] = child[nd]
            stack[sp + 1] = child[nd] + 1
            sp += 2
    return group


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
        self.group_of = _group_of(self.start, self.end, self.child, pos.shape[0], GROUP_SIZE)
        nn = self.start.shape[0]
        self.node_lo = np.empty((nn, 3))
        self.node_hi = np.empty((nn, 3))
        self.node_rmax = np.empty(nn)
        self.nodes = np.empty((nn, 8))
        return order

    def refit(self, pos, radius):
        """Recompute boxes and radii for moved particles (same order, same topology)."""
        refit(pos, radius, self.start, self.end, self.child, self.node_lo, self.node_hi,
              self.node_rmax)
        pack_nodes(self.child, self.node_lo, self.node_hi, self.node_rmax, self.nodes)

    def neighbours(self, targets, pos, radius):
        """Symmetric neighbour lists: j != i with r_ij < max(R_i, R_j) for each target i.

        Returns (offsets, counts, list): the neighbours of targets[t] are
        list[offsets[t]:offsets[t] + counts[t]]. Each chunk of targets owns a region of the list
        sized from the largest mean count seen so far, so one pass suffices; a chunk that
        overflows makes the pass repeat with larger regions. The targets of one group node share a
        walk and its gathered candidates (``_chunk_lists``); the lists are the same as a walk per
        target would give.
        """
        nchunk = (targets.shape[0] + CHUNK - 1) // CHUNK
        while True:
            region = CHUNK * self.per_target
            out = np.empty(nchunk * region, np.int32)
            offsets, counts, fitted = _neighbour_pass(
                targets, pos, radius, self.group_of, self.start, self.end, self.nodes,
                self.box_size, self.periodic, region, out)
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
