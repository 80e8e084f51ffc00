"""A glass: random positions in a periodic box relaxed to uniform density by the SPH pressure force
(isothermal, no dissipation) with all velocity removed after every step (overdamped relaxation,
as GADGET's glass files are made), x += a dt^2/2, dt = 0.3 h/c."""
import numpy as np

from ..density import LIST_PAD, density_pass
from ..forces import sph_forces
from ..mhd import CLEAN_NONE
from ..state import Box, State
from ..tree import Tree


def relax(n, ndim, steps=60, seed=0, hfact=1.2, step_factor=0.2):
    """n particles of unit total mass in the unit periodic box [0, 1)^ndim; returns (N, 3)."""
    rng = np.random.default_rng(seed)
    box = Box.make(ndim, [0.0] * 3, [1.0] * 3, periodic=True)
    st = State.allocate(n, box, 5.0 / 3.0)
    st.pos[:, :ndim] = rng.random((n, ndim))
    st.mass[:] = 1.0 / n
    st.h[:] = hfact * (1.0 / n) ** (1.0 / ndim)
    st.u[:] = 1.0
    tree = Tree(ndim, box.lo, box.size, box.periodic)
    targets = np.arange(n)
    scratch = np.empty(n)
    c = np.sqrt(st.gamma * (st.gamma - 1.0))
    for _ in range(steps):
        box.wrap(st.pos)
        order = tree.build(st.pos, st.h)
        st.reorder(order)
        radius = 2.0 * LIST_PAD * st.h
        tree.refit(st.pos, radius)
        lists = density_pass(tree, st, targets, radius, hfact, 1e-6)
        sph_forces(targets, *lists, st.pos, st.vel, st.mass, st.u, st.h, st.rho, st.omega,
                   st.alpha, st.alpha_u, st.B, st.psi, st.alpha_B, st.divB, st.divv, st.frozen,
                   box.size, box.periodic, ndim, st.gamma, False, 0, 0.0, CLEAN_NONE, 1.0, False, 0.0,
                   st.acc, st.dudt, scratch, scratch, st.dBdt, st.dpsidt)
        st.pos += step_factor * st.acc * (st.h[:, None] / c) ** 2
    box.wrap(st.pos)
    return st.pos
