"""Kick-drift-kick leapfrog with individual block timesteps, and the run loop with restarts.

One step at integer time ti: the active particles (whose step ends at ti) get fresh neighbour
lists, density and forces; they receive the closing half kick of their old step and, after the
timestep criteria and the Saitoh-Makino limiter (timestep.py), the opening half kick of the new
one; then every particle drifts (position, density, h) to the next time at which any step ends.
Inactive particles enter the force sums with velocity, energy, B and psi predicted when a sum
first needs them (Simulation._predict).

The run is cut into synchronisation intervals between consecutive output and diagnostic times.
Each interval starts from a synchronised state, complete with the rates of the evaluation that
closed the last one (a snapshot holds them), so a run resumed from a snapshot repeats exactly
what the uninterrupted run does.

Cosmological runs keep physical positions and velocities but step only the peculiar motion: the
drift moves the Hubble flow of the background exactly (timestep.drift) and acc is the peculiar
acceleration (_gravity), which is the comoving leapfrog of GADGET-2 written in physical variables
(solver/cosmology.py). A homogeneous sphere then expands as a(t) at any step, so max_dlna bounds
only the error of the peculiar motion (tests/test_cosmological.py).

TreePM (``pm_mesh`` > 0): the long-range gravity of solver/pm.py is a kick of its own on the
longest step (the PM step, at whose ends every particle is synchronised), as in GADGET-2
(Springel 2005, sec. 4): a closing and an opening half kick of every particle at each PM step's
end, with the mesh field of the positions there, while the short-range tree gravity and the
SPH forces go through the block steps in between. Velocity predictions inside a PM step miss
the long-range kick's share of the time elapsed; the long-range field is smooth on the scale
r_s >> h, so that is a common offset of all neighbours and no velocity difference feels it.

Each synchronisation point has one evaluation with every particle active, the closing one of
an interval: its forces give the last half kicks of the interval and the first of the next, as
at every other step boundary (GADGET-2 too evaluates once there). The opening of the next
interval takes them from the state, which holds them at a synchronisation point: gravity
(acc_grav, phi: ``gravity_current``; the diagnostics' potential energy is the closing one's phi)
and the gas's SPH rates (acc_hydro, du/dt, dB/dt, dpsi/dt, v_sig, lap u, div v, Omega:
``sph_current``), in memory or in the snapshot resumed from; it finds only the neighbour lists
again, from the state, for the timestep limiter. Before, the opening evaluated the SPH forces a
second time from the kicked velocities, which took 14% of a cluster run's early time
(benchmarks/SPH.md, "One SPH evaluation per synchronisation point").
"""
import time as wallclock
from pathlib import Path

import numpy as np

from . import gravity, io
from .cosmology import Cosmology
from .pm import MeshGravity
from .density import LIST_PAD, density_pass
from .forces import sph_forces
from .mhd import (CLEAN_FAST, CLEAN_NONE, CLEAN_SIGNAL, RESIST_ARTIFICIAL, RESIST_NONE,
                  RESIST_PHYSICAL)
from .schemes import RESISTIVITY_CODE, SCHEMES
from .state import all_finite
from .switches import update_resistivity_switch, update_switches
from .timestep import (TICK_BITS, courant_factor, drift, due, kick, members, new_steps,
                       next_end, predict, wake_neighbours)
from .tree import Tree
from .units import COSMO

REBUILD_EVERY = 8  # steps at least between Morton re-sorts while few are active (refits between)
PROGRESS_SECONDS = 30.0  # wall time between progress lines
FINITE_FIELDS = ("vel", "u", "B", "psi", "h", "rho", "pos")  # after every step, causes first


class RunError(RuntimeError):
    """A run cannot go on (a non-finite state, a step below the timeline's resolution, bad
    initial conditions): the message says what, where and when; the CLI prints it without a
    traceback."""


class Simulation:
    """The state and the numerical parameters of one run."""

    def __init__(self, state, params):
        self.state = state
        self.p = params
        scheme = SCHEMES[params["scheme"]]
        self.mhd = scheme.mhd
        resistivity = params["resistivity"] or scheme.resistivity
        cleaning = scheme.cleaning if params["cleaning"] is None else params["cleaning"]
        self.cleaning = (CLEAN_NONE if not cleaning else
                         CLEAN_SIGNAL if params["cleaning_speed"] == "signal" else CLEAN_FAST)
        self.courant = courant_factor(params["courant"], self.mhd and bool(self.cleaning),
                                      params["sigma"])
        self.switch = RESISTIVITY_CODE[resistivity] if resistivity in ("pm05", "tp13") else 0
        if resistivity == "none":
            self.resistivity = RESIST_NONE
        elif resistivity == "constant" and params["eta"] is not None:
            self.resistivity = RESIST_PHYSICAL
        else:
            self.resistivity = RESIST_ARTIFICIAL
            if resistivity == "constant":
                state.alpha_B[:] = params["alpha_B_constant"]
        self.gravity = params["gravity"]
        self.cosmo = None if params["z_end"] is None else Cosmology(**params["cosmology"])
        self.gravity_tree = gravity.GravityTree(quadrupole=params["quadrupole"])
        self.mesh = MeshGravity(params["pm_mesh"], workers=params["threads"]) \
            if self.gravity and params["pm_mesh"] else None
        self._mesh_current = False  # acc_long, phi_long are those of the current positions
        # acc_grav and phi hold every particle's gravity at the current positions: after an
        # evaluation with every particle active (an interval's closing one), and in the snapshot
        # a run resumes from (written at a synchronisation point); a drift clears it
        self.gravity_current = False
        self.steps_since_gravity_build = REBUILD_EVERY
        self.lambda_term = 0.0 if self.cosmo is None else self.cosmo.lambda_term
        self.dt_tick = 0.0
        self._t_sync = state.time  # the time of the last synchronisation (ti = 0)
        self._seen = np.zeros(state.n, np.bool_)  # scratch of _predict
        self._wake_end = np.full(state.n, -1, np.int64)  # scratch of wake_neighbours
        # the gas's SPH rates (acc_hydro, dudt, dBdt, dpsidt, vsig, lap_u, divv, omega) are
        # those of an evaluation with all the gas active at the current positions (an
        # interval's closing one, or the snapshot's a run resumes from): the opening reuses them
        self.sph_current = False
        box = state.box
        self.tree = Tree(box.ndim, box.lo, box.size, box.periodic)
        self.steps_since_sort = REBUILD_EVERY
        self.gas_updates_since_sort = 0.0
        self.n_steps = 0
        self.n_updates = 0
        self.n_updates_reported = 0
        self.n_evaluations = 0  # force evaluations (steps, and the closing one of each interval)
        self.progress = None  # a Progress, set by run()

    # -- forces -----------------------------------------------------------------------------
    def _sort_or_refit(self, fraction_active):
        """The SPH tree over the gas (particles [0, n_gas)); returns whether the gas was
        re-sorted. A Morton re-sort of the gas when many are active, or after REBUILD_EVERY
        steps once the gas updates since the last sort add up to a quarter of the gas; a refit
        in between. A sort (Morton keys, argsort, nodes, the gas's arrays reordered) costs about
        as much as N/17 particle updates (8.5 ms at 75,776 particles in the 2D Orszag-Tang run,
        at 1.9 us per update; benchmarks/SPH.md): 6% of an all-active step, at most 24% of one
        with a quarter active, where a sort every 8 steps at 1% active would add ~75%.
        Refits instead of sorts over 8 all-active steps were no faster: in 100 s of the
        Orszag-Tang run they saved 10 s of sorts and cost 10 s more in the neighbour lists, as
        the leaves' boxes grow with the flow. Stops the run if a neighbour radius reaches half
        a periodic box, where the minimum image would miss a neighbour's second copy."""
        s = self.state
        s.box.wrap(s.pos)
        gas = s.gas
        self.radius = 2.0 * LIST_PAD * s.h[gas]
        half = 0.5 * s.box.size[s.box.periodic]
        if half.size and self.radius.max() >= half.min():
            i = int(np.argmax(self.radius))
            raise RunError(f"the neighbour radius 2 h {LIST_PAD} = {self.radius[i]:.4g} of "
                           f"particle ID {s.ids[i]} reaches half the periodic box "
                           f"({half.min():.4g}): the minimum image misses neighbours; use more "
                           "particles across or a larger box")
        self.gas_updates_since_sort += fraction_active * s.n_gas
        sort = fraction_active > 0.25 or (self.steps_since_sort >= REBUILD_EVERY and
                                          self.gas_updates_since_sort >= 0.25 * s.n_gas)
        if sort:
            order = self.tree.build(s.pos[gas], self.radius)
            s.reorder(order)
            self.radius = self.radius[order]
            self.steps_since_sort = 0
            self.gas_updates_since_sort = 0.0
            self.steps_since_gravity_build = REBUILD_EVERY  # the gravity tree's order is stale
        self.tree.refit(s.pos[gas], self.radius)
        self.steps_since_sort += 1
        return sort

    def forces(self, ti_now):
        """Density and forces of the particles active at ti_now (acc, dudt, dBdt, dpsidt, and
        the gas's vsig and lap_u).

        Returns (targets, lists): the active particles, gas first, with their SPH neighbour lists
        (empty for dark matter). At an interval's opening every particle is active at the
        positions of the last one's closing evaluation, whose rates the state holds
        (``sph_current``; in memory, or in the snapshot resumed from): they are reused, as at
        every other step boundary, and only the neighbour lists are found again (for the
        timestep limiter), from the state alone, so that a resumed run repeats them."""
        s = self.state
        targets = due(s.ti_begin, s.ti_step, ti_now)
        if s.n_gas and self._sort_or_refit(np.searchsorted(targets, s.n_gas) / s.n_gas):
            targets = due(s.ti_begin, s.ti_step, ti_now)  # the sort permuted the gas
        gas_targets = targets[targets < s.n_gas]
        # dark matter's acc is summed from zero; the gas's is set by sph_forces, after the
        # prediction has read the old one
        s.acc[targets[targets >= s.n_gas]] = 0.0
        if not s.n_gas:
            lists = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        elif self.sph_current and gas_targets.shape[0] == s.n_gas:
            lists = self.tree.neighbours(gas_targets, s.pos, self.radius)
            s.acc[gas_targets] = s.acc_hydro[gas_targets]
        else:
            lists = self._sph_forces(gas_targets, ti_now)
            s.acc_hydro[gas_targets] = s.acc[gas_targets]
            self.sph_current = gas_targets.shape[0] == s.n_gas
        if self.gravity:
            self._gravity(targets, self._t_sync + ti_now * self.dt_tick)
        n_dm = targets.shape[0] - gas_targets.shape[0]
        offsets, counts, nbrs = lists
        lists = (np.concatenate([offsets, np.zeros(n_dm, np.int64)]),
                 np.concatenate([counts, np.zeros(n_dm, np.int64)]), nbrs)
        self.n_updates += targets.shape[0]
        self.n_evaluations += 1
        return targets, lists

    def _sph_forces(self, targets, ti_now):
        """Density, hydro and MHD forces of the active gas; returns their neighbour lists."""
        s = self.state
        p = self.p
        box = s.box
        curl = gradb = None
        if self.mhd:
            curl = np.empty((s.n_gas, 3))
            gradb = np.empty(s.n_gas)
        lists = density_pass(self.tree, s, targets, self.radius, p["hfact"], p["h_tolerance"],
                             curl, gradb, lambda lists: self._predict(targets, lists, ti_now))
        if self.mhd and self.switch:
            update_resistivity_switch(targets, s.ti_step[targets] * self.dt_tick, s.h, s.rho,
                                      s.B_pred, s.divB, curl, gradb, s.u, s.B, s.gamma,
                                      s.alpha_B, self.switch, p["alpha_B_max"],
                                      p["pm05_decay"] == "fast")
        sph_forces(targets, *lists, s.pos, s.vel_pred, s.mass, s.u_pred, s.h, s.rho, s.omega,
                   s.alpha, s.alpha_u, s.B_pred, s.psi_pred, s.alpha_B, s.divB, s.divv, s.frozen,
                   box.size, box.periodic, box.ndim, s.gamma, self.mhd, self.resistivity,
                   p["eta"] or 0.0, self.cleaning, p["sigma"], p["psi_divv_term"],
                   p["beta_borve"], s.acc, s.dudt, s.vsig, s.lap_u, s.dBdt, s.dpsidt)
        return lists

    def _predict(self, targets, lists, ti_now):
        """Predicted v, u, B, psi at ti_now of the active gas and their neighbours, the only
        particles whose predicted values the SPH sums, switches and kicks read (all the gas
        when more than a quarter is active: then the search for the distinct ones costs more)."""
        s = self.state
        if targets.shape[0] > s.n_gas // 4:
            idx = np.arange(s.n_gas)
        else:
            idx = members(targets, *lists, self._seen)
        predict(idx, ti_now, self.dt_tick, s.vel, s.vel_pred, s.acc, s.u, s.u_pred, s.dudt, s.B,
                s.B_pred, s.dBdt, s.psi, s.psi_pred, s.dpsidt, s.ti_begin, s.ti_step)

    def _gravity(self, targets, t):
        """Softened tree gravity from every particle on the targets (added to acc) at time t;
        in cosmological runs acc is the peculiar acceleration, the gravity plus
        Omega_m H0^2 r / (2 a^3) (the uniform background's pull and the Lambda term against
        a''/a: solver/cosmology.py), because the drift moves the Hubble flow exactly."""
        s = self.state
        if self.gravity_current and targets.shape[0] == s.n:
            self._reuse_gravity(targets, t)
            return
        # the tree keeps its own particle order, rebuilt after every SPH sort (a refit keeps the
        # leaves, which must hold the same particles); mass and softening are re-gathered as the
        # softening changes with redshift
        eps = self.softening()
        if self.gravity_tree.n != s.n or self.steps_since_gravity_build >= REBUILD_EVERY:
            self.gravity_tree.build(s.pos, s.mass, eps)
            self.steps_since_gravity_build = 0
        else:
            self.gravity_tree.refit(s.pos, s.mass, eps)
        self.steps_since_gravity_build += 1
        theta, alpha, G = self.p["opening_angle"], self.p["opening_alpha"], self.p["G"]
        split = 0.0 if self.mesh is None else self.mesh.r_s
        a_old = None
        if self.p["opening_criterion"] == "relative":
            a_old = s.acc_grav[targets]
            if not np.all(a_old.any(axis=1)):  # no a_old yet: a geometric pass gives it
                a_old = self.gravity_tree.field(targets, theta, G=G, split=split)[0] \
                    + s.acc_long[targets]
        acc, phi = self.gravity_tree.field(targets, theta, G=G, a_old=a_old, alpha=alpha,
                                           split=split)
        s.acc_grav[targets] = acc + s.acc_long[targets]
        s.acc[targets] += acc
        s.phi[targets] = phi + s.phi_long[targets]
        self.gravity_current = targets.shape[0] == s.n
        self._background(targets, t)

    def _reuse_gravity(self, targets, t):
        """The opening evaluation of an interval (every particle active at the positions of the
        last one's closing evaluation): the short-range gravity acc_grav - acc_long of that
        evaluation, or of the snapshot resumed from, instead of a second walk (GADGET-2 too uses
        one gravity evaluation at each synchronisation point). The same arithmetic on the same
        stored bits in a straight and a resumed run, so a resume stays exact."""
        s = self.state
        s.acc[targets] += s.acc_grav[targets] - s.acc_long[targets]
        self._background(targets, t)

    def _background(self, targets, t):
        """Cosmological runs: the peculiar acceleration's background term (see _gravity)."""
        if self.cosmo is not None:
            s = self.state
            s.acc[targets] += self.cosmo.background_term(self.cosmo.scale_factor(t)) \
                * s.pos[targets]

    def _mesh_field(self):
        """The long-range acceleration and potential of every particle (acc_long, phi_long) at
        the current positions, and with it the split scale of the short-range walk; kept while
        the positions do not change (the end of one synchronisation interval and the start of
        the next; a re-sort of the particles permutes it with them). Assigned in the order of
        the particle IDs, so it does not depend on the arrays' order (pm.MeshGravity.field)."""
        s = self.state
        if self._mesh_current:
            return
        s.acc_long, s.phi_long = self.mesh.field(s.pos, s.mass, self.p["G"], s.ids)
        s.acc_long[s.frozen] = 0.0
        self._mesh_current = True

    def _long_range_kick(self, dt):
        """Half kick of every (unfrozen) particle by the long-range field: v += acc_long dt/2
        (KDK: the closing half kick of a PM step and the opening one of the next both use the
        field at their common end). Every particle is active at a PM step, so the forces that
        follow the closing half predict v from the kicked velocities."""
        s = self.state
        s.vel += 0.5 * dt * s.acc_long

    def initialise(self):
        """SPH density, h, Omega, div v and div B of the initial conditions, so that the t = 0
        diagnostics row and snapshot hold the same derived fields as every later one (a setup
        only sets its analytic density: the magnetic energy sum m B^2/(2 rho) differed by up to
        1e-3 of the total energy at a density jump). The evolution changes only within the h
        tolerance: each interval starts with this same evaluation."""
        self._synchronise()
        if self.mesh is not None:
            self._mesh_field()
        self.forces(0)
        self.n_updates = 0

    def _synchronise(self):
        """Every particle at the start of a step of zero length, predicted = evolved values."""
        s = self.state
        self._t_sync = s.time
        self.steps_since_gravity_build = REBUILD_EVERY  # a fresh tree, as a resumed run has
        s.ti_begin[:] = 0
        s.ti_step[:] = 0
        s.vel_pred[:] = s.vel
        s.u_pred[:] = s.u
        s.B_pred[:] = s.B
        s.psi_pred[:] = s.psi

    # -- one synchronisation interval ---------------------------------------------------------
    def advance_to(self, t1):
        """Integrate from the synchronised state at self.state.time to t1."""
        s = self.state
        p = self.p
        t0 = s.time
        n_ticks = np.int64(1) << TICK_BITS
        dt_tick = (t1 - t0) / n_ticks
        self.dt_tick = dt_tick
        max_ticks = n_ticks
        dt_max = np.inf if p["dt_max"] is None else p["dt_max"]
        if self.cosmo is not None:  # at most max_dlna in ln a per step (GADGET MaxSizeTimestep)
            dt_max = min(dt_max, p["max_dlna"] / self.cosmo.hubble(self.redshift()))
        if np.isfinite(dt_max):
            max_ticks = max(np.int64(1), np.int64(min(float(n_ticks), dt_max / dt_tick)))
        pm_ticks = np.int64(1) << (int(max_ticks).bit_length() - 1)  # the longest step
        self._synchronise()
        slot = np.full(s.n, -1, np.int64)  # slot[j] = index of j in targets, -1 if inactive
        ti = np.int64(0)
        while True:
            pm_step = self.mesh is not None and ti % pm_ticks == 0  # every particle active
            if pm_step:
                self._mesh_field()
                if ti > 0:  # the closing half kick, with the field at the step's end
                    self._long_range_kick(pm_ticks * dt_tick)
            targets, lists = self.forces(ti)
            dt_old = s.ti_step[targets] * dt_tick
            if ti == n_ticks:
                self._kick(targets, dt_old, np.zeros_like(dt_old))
                s.ti_begin[:] = ti
                s.ti_step[:] = 0
                break
            slot[targets] = np.arange(targets.shape[0])
            steps = new_steps(targets, *lists, slot, s.h, s.vsig, s.acc, s.acc_long,
                              self.softening(), s.ti_step, ti, dt_tick, max_ticks, self.courant,
                              p["force_factor"], p["eta_grav"] if self.gravity else 0.0)
            if steps.min() < 1:
                self._underflow(targets, steps, t0 + ti * dt_tick, dt_tick)
            wake_neighbours(targets, *lists, slot, steps, ti, s.ti_begin, s.ti_step, s.vel, s.u,
                            s.B, s.psi, s.acc, s.dudt, s.dBdt, s.dpsidt, dt_tick, self._wake_end)
            dt_new = steps * dt_tick
            gas = targets < s.n_gas
            update_switches(targets[gas], dt_new[gas], s.h, s.u_pred, s.divv, s.lap_u, s.alpha,
                            s.alpha_u, s.frozen, s.gamma, p["alpha_av_min"], p["alpha_av_max"],
                            p["conductivity"])
            self._kick(targets, dt_old, dt_new)
            if pm_step:
                self._long_range_kick(pm_ticks * dt_tick)
            s.ti_begin[targets] = ti
            s.ti_step[targets] = steps
            s.timebin[targets] = TICK_BITS - np.log2(steps).astype(np.int8)
            slot[targets] = -1
            ti_next = next_end(s.ti_begin, s.ti_step)
            self._drift(t0 + ti * dt_tick, t0 + ti_next * dt_tick)
            ti = ti_next
            self.n_steps += 1
            self._check_finite(targets, t0 + ti * dt_tick)
            if self.progress is not None:
                self.progress.step()
            if self.n_steps > p["max_steps"]:
                raise RunError(f"max_steps = {p['max_steps']} exceeded at "
                               f"{self.when(t0 + ti * dt_tick)}")
        s.box.wrap(s.pos)
        s.time = t1

    def when(self, t):
        """'t = ...' or, in cosmological runs, 'z = ...' at time t."""
        return f"t = {t:.6g}" if self.cosmo is None else f"z = {self.cosmo.redshift(t):.4g}"

    def _check_finite(self, targets, t):
        """Stop at once if the step left a non-finite value: positions (all particles drift),
        or the evolved and derived fields of the particles just updated (gas fields of gas)."""
        s = self.state
        gas = targets[targets < s.n_gas]
        for name in FINITE_FIELDS:
            if name == "pos" and all_finite(s.pos.reshape(-1)):
                continue
            idx = slice(None) if name == "pos" else targets if name == "vel" else gas
            bad = ~np.isfinite(s.arrays[name][idx])
            if bad.any():
                i = np.arange(s.n)[idx][np.flatnonzero(bad.reshape(bad.shape[0], -1).any(1))[0]]
                raise RunError(f"non-finite {name} ({s.arrays[name][i]}) of particle ID "
                               f"{s.ids[i]} at position {s.pos[i]} in step {self.n_steps} at "
                               f"{self.when(t)}; the run stops, its last snapshot is the last "
                               "good state")

    def _underflow(self, targets, steps, t, dt_tick):
        """The RunError of a step shorter than one tick of the timeline, naming the particles
        and the criterion that set their steps (timestep.py's, with its constants)."""
        s = self.state
        p = self.p
        a = np.linalg.norm(s.acc + s.acc_long, axis=1)
        eps = self.softening()
        lines = []
        for k in np.flatnonzero(steps < 1)[:5]:
            i = targets[k]
            with np.errstate(divide="ignore", invalid="ignore"):
                crit = {"Courant": self.courant * s.h[i] / s.vsig[i],
                        "force": p["force_factor"] * np.sqrt(s.h[i] / a[i]),
                        "gravity": np.sqrt(2 * p["eta_grav"] * eps[i] / a[i])
                        if self.gravity else np.inf}
            crit = {c: v if v > 0 and np.isfinite(v) else np.inf for c, v in crit.items()}
            name = min(crit, key=crit.get)
            if crit[name] >= dt_tick:  # its own criteria allow a tick: a neighbour's step rules
                name = "limiter (4x a neighbour's)"
            lines.append(f"particle ID {s.ids[i]} at {s.pos[i]}: {name} step, own criteria "
                         f"{min(crit.values()):.3g}")
        raise RunError(f"timestep underflow in step {self.n_steps} at {self.when(t)}: "
                       f"{int((steps < 1).sum())} particle(s) need a step shorter than "
                       f"2^-{TICK_BITS} of the interval ({dt_tick:.3g}); " + "; ".join(lines))

    def write(self, path):
        """A snapshot of the synchronised state (cosmological runs: with the redshift, the
        cosmology and the physical units of solver/units.py)."""
        if self.cosmo is None:
            io.write_snapshot(path, self.state, self.p)
        else:
            io.write_snapshot(path, self.state, self.p, units=COSMO.snapshot_attrs,
                              header=self.cosmo.snapshot_attrs(self.redshift()))

    def redshift(self):
        return self.cosmo.redshift(self.state.time)

    def softening(self):
        """Softening lengths now: eps = soft min(1, (1 + z_soft)/(1 + z)) in cosmological runs
        (comoving before z_soft_physical, fixed in physical units after; soft is the physical
        value at z <= z_soft_physical), eps = soft otherwise."""
        s = self.state
        if self.cosmo is None:
            return s.soft
        z = self.cosmo.redshift(s.time)
        return s.soft * min(1.0, (1.0 + self.p["z_soft_physical"]) / (1.0 + z))

    def _drift(self, t, t_end):
        """Every particle from t to t_end (timestep.drift; the Hubble flow exactly in
        cosmological runs)."""
        s = self.state
        self._mesh_current = self.gravity_current = self.sph_current = False
        if self.cosmo is None:
            drift(t_end - t, s.pos, s.vel, s.rho, s.h, s.divv, s.frozen, s.box.ndim)
            return
        c = self.cosmo
        a, a_end = c.scale_factor(t), c.scale_factor(t_end)
        drift(t_end - t, s.pos, s.vel, s.rho, s.h, s.divv, s.frozen, s.box.ndim, a_end / a,
              c.hubble_of_a(a), c.hubble_of_a(a_end), a_end * a * c.drift_factor(t, t_end))

    def _kick(self, targets, dt_old, dt_new):
        s = self.state
        kick(targets, dt_old, dt_new, s.vel, s.vel_pred, s.u, s.u_pred, s.B, s.B_pred, s.psi,
             s.psi_pred, s.acc, s.dudt, s.dBdt, s.dpsidt, s.frozen)

    def diagnostics(self):
        """One row of diagnostics.csv (at a synchronisation point)."""
        s = self.state
        e = s.energies()
        mom = e.pop("momentum")
        if self.gravity:  # phi of the closing evaluation, in which every particle was active
            if not self.gravity_current:
                raise RuntimeError("diagnostics away from a synchronisation point")
            e["potential_energy"] = 0.5 * np.sum(s.mass * s.phi)
            if self.lambda_term:  # the potential of the repulsion -Omega_L H0^2 r^2 / 2
                e["potential_energy"] -= 0.5 * self.lambda_term * np.sum(
                    s.mass * np.sum(s.pos ** 2, axis=1))
        row = {"time": s.time, **e, "total_energy": sum(e.values()),
               "momentum_x": mom[0], "momentum_y": mom[1], "momentum_z": mom[2],
               "n_steps": self.n_steps, "n_updates": self.n_updates,
               "n_active": self.n_updates - self.n_updates_reported,
               "timebin_min": int(s.timebin.min()), "timebin_max": int(s.timebin.max())}
        if self.mhd:
            err = s.divb_error()
            row["mean_log_divb_error"] = float(np.mean(err[np.isfinite(err)])) if \
                np.isfinite(err).any() else np.nan
        return row


def sync_times(p):
    """Output times and the diagnostic times, sorted, ending at t_end: n_diagnostics intervals
    evenly in time (idealised runs) or about evenly in ln a (cosmological runs, so that early
    times, when everything changes fastest, are sampled as densely as late ones).

    A cosmological interval is cut into a power of two of equal longest steps, each at most
    max_dlna / H at its start (advance_to): an interval of 4.1 such steps would get 8 of half
    the length. So a diagnostic interval is 2^k of them exactly, with 2^k the power of two
    nearest below ln(a_end/a_start) / (n_diagnostics max_dlna): at least n_diagnostics rows,
    and the steps max_dlna long wherever no output splits an interval."""
    t0, t_end = p["t_start"], p["t_end"]
    if p["z_end"] is None:
        diag = np.linspace(t0, t_end, p["n_diagnostics"] + 1)[1:]
    else:
        cosmo = Cosmology(**p["cosmology"])
        span = np.log1p(p["z_start"]) - np.log1p(p["z_end"])
        steps = 2.0 ** max(0, int(np.floor(np.log2(span / (p["n_diagnostics"] * p["max_dlna"])))))
        diag = []
        t = t0
        while t < t_end:
            t += steps * p["max_dlna"] / cosmo.hubble(cosmo.redshift(t)) * (1.0 - 1e-9)
            diag.append(min(t, t_end))
        diag = np.array(diag)
    exact = set(p["output_times"]) | {t_end}
    near = lambda t: any(abs(t - e) <= 1e-9 * abs(t_end) for e in exact)
    return sorted(t for t in exact | {float(t) for t in diag if not near(t)} if t > t0)


class Progress:
    """Where a run stands, printed at most every PROGRESS_SECONDS of wall time: the redshift (or
    time), the fraction of the run done (in ln a, or t), the wall time so far and an estimate of
    what is left (from the rate since the run or its resume began), microseconds of wall time per
    particle update and the active fraction (updates per step over the particle number), both
    since the last line. ``figures`` gives the same numbers for a diagnostics row."""

    def __init__(self, sim, t_end, wall_before, log):
        self.sim = sim
        self.log = log
        self.x0 = self._x(sim.state.time)
        self.x_end = self._x(t_end)
        self.start = wallclock.time()
        self.wall_before = wall_before  # wall seconds of the run before this process
        self.first = self.last = (self.start, sim.n_updates, sim.n_evaluations)
        self.printed = -np.inf

    def _x(self, t):
        return t if self.sim.cosmo is None else -np.log1p(self.sim.cosmo.redshift(t))

    def figures(self, since=None):
        """(fraction done, wall so far, wall left, us per update, active fraction) now;
        ``since`` = (wall, n_updates, n_evaluations) of the rates' start (default: the last
        line)."""
        sim = self.sim
        now = wallclock.time()
        w, n_upd, n_eval = self.last if since is None else since
        frac = (self._x(sim.state.time) - self.x0) / (self.x_end - self.x0) \
            if self.x_end > self.x0 else 1.0
        done = (self._x(sim.state.time) - self._x_first()) / (self.x_end - self._x_first())
        wall = self.wall_before + now - self.start
        left = (now - self.start) * (1.0 - frac) / frac if frac > 0 else np.nan
        upd = sim.n_updates - n_upd
        us = 1e6 * (now - w) / upd if upd else np.nan
        evaluations = sim.n_evaluations - n_eval
        active = upd / (evaluations * sim.state.n) if evaluations else np.nan
        return done, wall, left, us, active

    def _x_first(self):
        return self._x(self.sim.p["t_start"])

    def step(self, force=False, whole=False):
        """Print a line if PROGRESS_SECONDS have passed since the last (or if ``force``; with
        ``whole``, the rates of the whole run in this process, for its last line)."""
        now = wallclock.time()
        if not force and now - self.printed < PROGRESS_SECONDS:
            return
        done, wall, left, us, active = self.figures(self.first if whole else None)
        rates = "" if not np.isfinite(us) else \
            f"  {us:.3g} us/update  active {100 * active:.3g}%"
        self.log(f"{self.sim.when(self.sim.state.time)}  {100 * done:5.1f}% done  "
                 f"wall {_hms(wall)}  left ~{_hms(left)}{rates}")
        self.printed = now
        self.last = (now, self.sim.n_updates, self.sim.n_evaluations)


def _hms(seconds):
    if not np.isfinite(seconds):
        return "?"
    m, sec = divmod(int(round(seconds)), 60)
    return f"{m // 60}:{m % 60:02d}:{sec:02d}"


def check_initial_state(state, source):
    """Refuse initial conditions with a non-finite value or a non-positive mass, naming the
    snapshot dataset (contracts.md's names) and where they came from."""
    for part, datasets, idx in (("PartType0", io.GAS_DATASETS | io.MHD_DATASETS,
                                 slice(0, state.n_gas)),
                                ("PartType1", io.DM_DATASETS, slice(state.n_gas, state.n))):
        for name, (key, _) in datasets.items():
            values = state.arrays[key][idx]
            if values.dtype.kind == "f" and not np.isfinite(values).all():
                raise RunError(f"initial conditions {source}: {part}/{name} holds non-finite "
                               f"values ({int((~np.isfinite(values)).sum())} of them)")
        masses = state.mass[idx]
        if len(masses) and masses.min() <= 0.0:
            raise RunError(f"initial conditions {source}: {part}/Masses holds "
                           f"{int((masses <= 0).sum())} non-positive masses (smallest "
                           f"{masses.min():.3g}); masses must be > 0")


def _latest_checkpoint(out):
    candidates = sorted(out.glob("snapshots/snap_*.h5")) + [out / "checkpoint.h5"]
    best, best_t = None, -np.inf
    for c in candidates:
        if c.exists():
            t = io.read_snapshot_time(c)
            if t > best_t:
                best, best_t = c, t
    return best


def run(params, out_dir, make_state, log=print):
    """Run (or resume) the simulation of ``params`` into ``out_dir``; returns the final State.

    ``make_state(params)`` builds the initial conditions. A run killed at any point resumes from
    its latest snapshot or checkpoint, if it has the same parameters and input files (their
    SHA-256, io.input_digests); ``final.h5`` is written last, so its presence means done.
    """
    out = Path(out_dir)
    params = {**params, **io.input_digests(params)}
    (out / "snapshots").mkdir(parents=True, exist_ok=True)
    diag_path = out / "diagnostics.csv"
    ckpt = _latest_checkpoint(out)
    if ckpt is not None:
        state, stored = io.read_snapshot(ckpt)
        a, b = io.comparable(stored), io.comparable(params)
        if a != b:
            differ = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
            raise RunError(f"{out} holds a run with other parameters ({', '.join(differ)} "
                               f"differ, from {ckpt}); remove it or choose another --out")
        rows = io.read_rows(diag_path, until=state.time)
        log(f"resuming from {ckpt} at t = {state.time:.6g}")
    else:
        state = make_state(params)
        check_initial_state(state, params.get("ics_file", f"of setup {params['setup']}"))
        state.time = params["t_start"]
        rows = []
    sim = Simulation(state, params)
    if rows:
        sim.n_steps, sim.n_updates = rows[-1]["n_steps"], rows[-1]["n_updates"]
        sim.n_updates_reported = sim.n_updates
        sim.gravity_current = sim.gravity  # the snapshot's acc_grav and phi are of its positions
        sim.sph_current = io.holds_sph_rates(ckpt)  # and its SPH rates (older ones lack them)
    else:
        sim.initialise()
        rows.append({**sim.diagnostics(), "wall_seconds": 0.0})
    outputs = list(params["output_times"])
    if state.time == params["t_start"] and state.time in outputs:
        sim.write(out / "snapshots" / "snap_0000.h5")
    last_ckpt = wallclock.time()
    sim.progress = Progress(sim, params["t_end"], rows[-1]["wall_seconds"], log)
    sim.progress.step(force=True)
    for t1 in sync_times(params):
        if t1 <= state.time * (1 + 1e-12):
            continue
        interval = (wallclock.time(), sim.n_updates, sim.n_evaluations)
        sim.advance_to(t1)
        row = sim.diagnostics()
        sim.n_updates_reported = sim.n_updates
        done, wall, left, us, active = sim.progress.figures(since=interval)
        if sim.cosmo is not None:
            row["redshift"] = sim.redshift()
        row.update({"fraction_done": done, "wall_seconds": wall, "wall_left_seconds": left,
                    "us_per_update": us, "active_fraction": active})
        rows.append(row)
        io.write_table(diag_path, rows)
        if t1 in outputs:
            sim.write(out / "snapshots" / f"snap_{outputs.index(t1):04d}.h5")
        elif wallclock.time() - last_ckpt > params["checkpoint_seconds"]:
            sim.write(out / "checkpoint.h5")
            last_ckpt = wallclock.time()
        sim.progress.step()
    sim.progress.step(force=True, whole=True)
    sim.write(out / "final.h5")
    (out / "checkpoint.h5").unlink(missing_ok=True)
    return state
