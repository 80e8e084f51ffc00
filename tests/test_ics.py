"""Zoom initial conditions (solver/ics): the realised power spectrum and sigma_8, the nested
levels against a full-resolution realisation of the same noise, the particle ICs and their
GRAFIC files, and the configuration checks."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from solver.cosmology import Cosmology
from solver.ics import build, cluster, grafic, zoom
from solver.gravity import direct_summation
from solver.ics.grf import Grid, coherence, level_noise, power_spectrum, realise
from solver.units import COSMO as UNITS

COSMO = Cosmology()
Z = 60.0


def _modes(field, box):
    """|k| (h/Mpc) and the estimate |delta_k|^2 dx^6 / V of P of each mode of a periodic grid."""
    n = field.shape[0]
    dx = box / n
    k1 = 2 * np.pi * np.fft.fftfreq(n, dx)
    kx, ky, kz = np.meshgrid(k1, k1, k1, indexing="ij")
    power = np.abs(np.fft.fftn(field)) ** 2 * dx ** 6 / box ** 3
    return np.sqrt(kx ** 2 + ky ** 2 + kz ** 2), power


def test_power_spectrum_and_sigma8_of_the_parent_field():
    box, n = 200.0, 64
    real = realise(3, box, n, [zoom.parent_grid(n)], COSMO, Z)
    k, power = _modes(real.fields[0][0], box)
    pk = power_spectrum(COSMO, Z)(k)
    # chi-square per bin: the modes of a real field come in +-k pairs, so a bin of N modes holds
    # N/2 independent ones, each |delta_k|^2 exponentially distributed (std = mean)
    edges = np.geomspace(2 * np.pi / box, np.pi * n / box, 16)
    chi2 = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (k >= lo) & (k < hi)
        n_ind = sel.sum() / 2
        chi2.append(((power[sel].mean() - pk[sel].mean()) / (pk[sel].mean() / np.sqrt(n_ind))) ** 2)
    # 15 bins: chi^2/bin has mean 1 and std sqrt(2/15) = 0.37; 2.2 is the 0.5% tail
    assert np.mean(chi2) < 2.2, chi2
    # sigma_8 of the realisation (top hat of 8 Mpc/h, scaled to z = 0) against its expectation
    # over the grid's own modes; the difference is within cosmic variance of this box
    x = k * 8.0
    w = np.where(x > 0, 3 * (np.sin(x) - x * np.cos(x)) / np.maximum(x, 1e-12) ** 3, 1.0)
    d0 = COSMO.growth(Z)
    s2 = np.sum(power * w ** 2) / box ** 3 / d0 ** 2
    e2 = np.sum(pk * w ** 2) / box ** 3 / d0 ** 2
    var = 2 * np.sum((pk * w ** 2 / box ** 3 / d0 ** 2) ** 2) / 2  # half the modes independent
    assert abs(s2 - e2) < 3 * np.sqrt(var), (np.sqrt(s2), np.sqrt(e2))
    # the grid's modes (box 200 Mpc/h, k > 0.031 h/Mpc) hold all but a few per cent of sigma_8^2
    assert np.sqrt(e2) == pytest.approx(COSMO.sigma8, rel=0.05)


def test_power_spectrum_of_refined_levels():
    """Three levels over the whole box (32^3, 2x, 4x): the finest level's realised power against
    P(k) in shells of the 2x level's Nyquist wavenumber k_N, across the splices' tapers (1/4 to
    3/4 of each coarser k_N), where a coarse band and the finer level's own noise, partly
    coherent, add (grf's weights V_l). With GRAFIC2's weights 1 - W it was 3.4% low there
    (benchmarks/ICS.md), with independent noises per level 32% low. The shells' estimates scatter
    by 1% between seeds (P(k) weights their low-k ends): the bounds are 3 of those."""
    box, n0 = 100.0, 32
    grids = [zoom.parent_grid(n0), Grid(1, 2, (0,) * 3, (2 * n0,) * 3),
             Grid(2, 4, (0,) * 3, (4 * n0,) * 3)]
    k_n = np.pi * 2 * n0 / box
    k, power = _modes(realise(0, box, n0, grids, COSMO, Z).fields[2][0], box)
    pk = power_spectrum(COSMO, Z)(k)
    for lo, hi in ((0.25, 0.75), (0.75, 1.0), (1.0, 1.5)):
        sel = (k >= lo * k_n) & (k < hi * k_n)
        assert power[sel].sum() / pk[sel].sum() == pytest.approx(1.0, abs=0.03), (lo, hi)


def test_noise_coherence_is_the_block_window():
    """grf.coherence, on which the splice's weights rest: a level's noise is its parent's,
    spread over each block (times r^{-3/2}), plus block-mean-free noise independent of it, so its
    correlation with the parent's at a wavevector k of the parent's grid is the DFT of the
    spread parent noise over the parent's: the block window D(k) / r^3, mode by mode."""
    n0, r = 16, 2
    coarse = level_noise(4, n0, [zoom.parent_grid(n0)], 0)
    spread = np.kron(coarse, np.ones((r, r, r))) / r ** 1.5
    m = np.rint(np.fft.fftfreq(n0) * n0).astype(int)
    fine_k = np.fft.fftn(spread)[np.ix_(*(m % (n0 * r),) * 3)]
    k = np.meshgrid(*(2 * np.pi * m / (n0 * r),) * 3, indexing="ij", sparse=True)  # 1/fine cell
    centre = np.exp(0.5j * (r - 1) * sum(k))  # the FFT's cell corners to the block centres
    ratio = fine_k * centre / (np.fft.fftn(coarse) * r ** 1.5)
    np.testing.assert_allclose(ratio, coherence(*k, 1.0, r) * np.ones(ratio.shape), atol=1e-9)


def test_fine_noise_averages_to_the_coarse_noise():
    n0 = 16
    grids = [zoom.parent_grid(n0), Grid(1, 4, (8, 12, 16), (24, 32, 20))]
    fine = level_noise(7, n0, grids, 1)
    coarse = level_noise(7, n0, grids, 0, (2, 3, 4), (6, 8, 5))
    avg = fine.reshape(6, 4, 8, 4, 5, 4).mean(axis=(1, 3, 5)) * 4 ** 1.5
    np.testing.assert_allclose(avg, coarse, atol=1e-12)
    # a cell's noise does not depend on the region drawn around it
    other = level_noise(7, n0, [grids[0], Grid(1, 4, (0, 0, 0), (64, 64, 64))], 1)
    np.testing.assert_array_equal(other[8:32, 12:44, 16:36], fine)
    assert abs(fine.mean()) < 4 / np.sqrt(fine.size) and abs(fine.std() - 1) < 0.02


@pytest.mark.parametrize("factors", [(4,), (2, 4)])
def test_zoom_matches_a_full_resolution_realisation_of_the_same_noise(factors):
    """The nested levels of a zoom (regions with a margin of 8 parent cells) against one
    periodic grid at the finest spacing made from the same noise: the issue asks < 1% rms in
    displacement inside the refined region (measured 0.19% for one level of 4)."""
    box, n0 = 100.0, 32
    lo0, side0 = 4, 24  # level 1: coarse cells 4..28; level 2 (if any): 8..24
    grids = [zoom.parent_grid(n0)]
    for i, f in enumerate(factors):
        lo, side = (lo0 + 4 * i), side0 - 8 * i
        grids.append(Grid(i + 1, f, (lo * f,) * 3, (side * f,) * 3))
    z = realise(5, box, n0, grids, COSMO, Z)
    f = factors[-1]
    full = realise(5, box, n0, [*grids[:-1], Grid(len(factors), f, (0, 0, 0), (n0 * f,) * 3)],
                   COSMO, Z)
    # the innermost 8 coarse cells (12..20), clear of every margin
    g = grids[-1]
    s = slice(12 * f - g.lo[0], 20 * f - g.lo[0])
    a = z.fields[-1][1:, s, s, s]
    b = full.fields[-1][1:, 12 * f:20 * f, 12 * f:20 * f, 12 * f:20 * f]
    err = np.sqrt(np.sum((a - b) ** 2, axis=0).mean() / np.sum(b ** 2, axis=0).mean())
    assert err < 0.01, err


def test_coarse_averaged_fine_field_equals_the_coarse_field_on_shared_modes():
    """Level 1 over the whole (periodic) box: its density, averaged over each parent cell, has
    the parent's Fourier modes below a quarter of the parent's Nyquist wavenumber (where the
    fine level takes them from the parent); the residual is the cell average's window at
    k <= k_N/4 (cos(k dx / 4) per axis, up to 2% at the shell's edge), measured 1.3%."""
    box, n0, r = 100.0, 32, 2
    real = realise(9, box, n0, [zoom.parent_grid(n0), Grid(1, r, (0, 0, 0), (n0 * r,) * 3)],
                   COSMO, Z)
    avg = real.fields[1][0].reshape(n0, r, n0, r, n0, r).mean(axis=(1, 3, 5))
    k, _ = _modes(avg, box)
    shared = (k > 0) & (k < 0.25 * np.pi * n0 / box)
    fa, fc = np.fft.fftn(avg)[shared], np.fft.fftn(real.fields[0][0])[shared]
    assert np.sqrt(np.mean(np.abs(fa - fc) ** 2) / np.mean(np.abs(fc) ** 2)) < 0.02


def test_refined_ics_conserve_mass_and_split_gas(small_zoom):
    CFG, masks = small_zoom
    n0 = CFG["n_parent"]
    _, _, parent = build.parent(CFG, COSMO)
    _, _, st = build.zoom_ics(CFG, masks, [2, 4], COSMO)
    # every parent cell's mass is shared among its children: the same total mass
    assert st.mass.sum() == pytest.approx(parent.mass.sum(), rel=1e-12)
    # finest level: one gas and one DM particle a cell, masses (Om - Ob) : Ob
    gas = st.mass[:st.n_gas]
    dm_fine = st.mass[-st.n_gas:]  # dark matter by level, the finest last
    assert st.n_gas == masks[1].sum() * 4 ** 3
    np.testing.assert_allclose(dm_fine / gas, (COSMO.omega_m - COSMO.omega_b) / COSMO.omega_b)
    levels = np.unique(np.round(st.mass[st.n_gas:] / parent.mass[0], 10))
    np.testing.assert_allclose(sorted(levels), sorted([(1 - COSMO.omega_b / COSMO.omega_m) / 64,
                                                       1 / 8, 1]))
    # the peculiar momentum: the zoom adds small-scale modes only, so the total is the parent's
    # (to the small-scale modes' share of the sphere's bulk flow, here < 2%)
    a = 1 / (1 + Z)
    H = COSMO.hubble(Z)
    p_zoom = np.sum(st.mass[:, None] * (st.vel - H * st.pos), axis=0)
    p_par = np.sum(parent.mass[:, None] * (parent.vel - H * parent.pos), axis=0)
    assert np.linalg.norm(p_zoom - p_par) < 0.02 * np.linalg.norm(p_par)
    # no two particles closer than a quarter of the finest spacing (physical); the gas-DM pair
    # offset is sqrt(3)/2 of it, the Zel'dovich displacements at z = 60 a small fraction
    dx = a * CFG["box_mpc_h"] / (n0 * 4) * 1000 / COSMO.h
    d, _ = cKDTree(st.pos).query(st.pos, k=2)
    assert d[:, 1].min() > 0.25 * dx
    # the gas: mean baryon density, T from the CMB coupling, B along x, B_phys = B_c (1+z)^2
    g = st.gas
    assert np.all(st.B[g, 1:] == 0) and np.all(st.B[g, 0] > 0)
    assert np.all(st.u[g] > 0) and np.all(st.ids > 0) and len(np.unique(st.ids)) == st.n


def test_merged_parent_cells_keep_mass_momentum_and_the_inner_tidal_field(small_zoom):
    """Beyond merge_radius the parent cells become one particle per 2 x 2 x 2 block (zoom
    .merged_cells): the same mass, centre of mass and peculiar momentum, the same particles
    inside, and the same force on the finest particles up to the blocks' higher multipoles
    (a cube of 8 equal masses has no quadrupole; the Zel'dovich displacements and the partial
    blocks at the sphere's surface give one). Measured by direct summation with the solver's
    softening (merge_radius 0.7 of the 16-cell radius, the blobs within 4.2 cells of the centre,
    z = 60): rms error 1.4e-3 of the peculiar acceleration (the total minus the homogeneous
    sphere's -4 pi G rho r / 3), radial bias 3.4e-5 of the total. Bounds: 1e-2 (the blocks'
    relative quadrupole seen from >= 7 cells, (1 / 7)^2 / 2) and the gravity solver's own 1e-4
    radial bias (tests/test_treepm.py)."""
    CFG, masks = small_zoom
    n0 = CFG["n_parent"]
    cfg = {**CFG, "merge_radius": 0.7}
    build.check(cfg, COSMO)
    _, _, full = build.zoom_ics(CFG, masks, [2, 4], COSMO, gas=False)
    _, _, st = build.zoom_ics(cfg, masks, [2, 4], COSMO, gas=False)
    merged = zoom.merged_cells(n0, 0.7)
    blocks = merged.reshape(n0 // 2, 2, n0 // 2, 2, n0 // 2, 2).any(axis=(1, 3, 5)).sum()
    assert st.n == full.n - merged.sum() + blocks
    assert st.mass.sum() == pytest.approx(full.mass.sum(), rel=1e-12)
    H = COSMO.hubble(Z)
    com = [(s.mass[:, None] * s.pos).sum(0) for s in (st, full)]
    mom = [(s.mass[:, None] * (s.vel - H * s.pos)).sum(0) for s in (st, full)]
    np.testing.assert_allclose(com[0], com[1], rtol=1e-10, atol=1e-10 * np.abs(com[1]).max())
    np.testing.assert_allclose(mom[0], mom[1], rtol=1e-10, atol=1e-10 * np.abs(mom[1]).max())
    heavy = np.isclose(st.soft, 2 * full.soft.max(), rtol=1e-12)  # a block's doubled spacing
    assert heavy.sum() == blocks and st.mass[heavy].max() == pytest.approx(8 * full.mass.max())
    # the particles left unmerged are the same particles
    keep = {tuple(p) for p in np.round(full.pos, 6)}
    assert all(tuple(p) in keep for p in np.round(st.pos[~heavy], 6))
    # the force on the finest particles (the same particles, in the same order, in both)
    a = 1 / (1 + Z)
    acc = [direct_summation(s.pos, s.mass, a * s.soft, np.flatnonzero(s.mass == s.mass.min())
                            [::4], UNITS.G)[0] for s in (full, st)]
    targets = full.pos[full.mass == full.mass.min()][::4]
    rho = COSMO.omega_m * COSMO.rho_crit(0.0) / a ** 3
    peculiar = acc[0] + 4 * np.pi / 3 * UNITS.G * rho * targets
    err = np.sqrt(((acc[1] - acc[0]) ** 2).sum(1).mean() / (peculiar ** 2).sum(1).mean())
    rhat = targets / np.linalg.norm(targets, axis=1)[:, None]
    bias = ((acc[1] - acc[0]) * rhat).sum(1).mean() / np.linalg.norm(acc[0], axis=1).mean()
    assert err < 1e-2 and abs(bias) < 1e-4, (err, bias)
    with pytest.raises(ValueError, match="merge_radius"):
        build.check({**CFG, "merge_radius": 0.2}, COSMO)
    # merged cells within MERGE_MARGIN cells of the refined region are refused where the masks
    # are known (check() sees only a lower bound of the region)
    with pytest.raises(ValueError, match="merge_radius"):
        build.zoom_ics({**CFG, "merge_radius": 0.4}, masks, [2, 4], COSMO, gas=False)


def test_grafic_files_round_trip_with_the_cosmology(tmp_path, small_zoom):
    CFG, masks = small_zoom
    n0 = CFG["n_parent"]
    real, level_masks, st = build.zoom_ics(CFG, masks, [2, 4], COSMO)
    cells = zoom.level_cells(real.grids, level_masks, n0)
    cluster.write_grafic(tmp_path, real, level_masks, COSMO, Z)
    for level, g in enumerate(real.grids):
        hdr, fields = grafic.read_level(tmp_path / f"level_{level:03d}")
        assert (hdr["n1"], hdr["n2"], hdr["n3"]) == g.shape
        assert hdr["astart"] == pytest.approx(1 / (1 + Z), rel=1e-6)
        assert hdr["omegam"] == pytest.approx(COSMO.omega_m, rel=1e-6)
        assert hdr["omegav"] == pytest.approx(COSMO.omega_lambda, rel=1e-6)
        assert hdr["h0"] == pytest.approx(100 * COSMO.h, rel=1e-6)
        dx = real.dx(level) / COSMO.h
        assert hdr["dx"] == pytest.approx(dx, rel=1e-6)
        assert hdr["x1o"] == pytest.approx(g.lo[0] * dx, rel=1e-6, abs=1e-6)
        np.testing.assert_allclose(fields["ic_deltab"], real.fields[level][0], rtol=1e-6,
                                   atol=1e-6 * np.abs(real.fields[level][0]).max())
        # v = a H f psi, psi in Mpc
        vf = fields["ic_velcx"] / (real.fields[level][1] / COSMO.h)
        a = 1 / (1 + Z)
        expect = a * COSMO.astropy.H(Z).value * COSMO.growth_rate(Z)
        assert np.median(vf) == pytest.approx(expect, rel=1e-5)
        # the refinement map marks the cells of this level's particles and of the finer levels
        refmap = fields["ic_refmap"] > 0
        assert refmap.sum() == zoom.level_masks(masks, n0)[level].sum() * g.factor ** 3
        assert np.all(refmap[cells[level]])


def test_configuration_checks_name_the_key(small_zoom):
    CFG, _ = small_zoom
    build.check(CFG, COSMO)
    with pytest.raises(ValueError, match="target_m200_msun"):
        build.check({**CFG, "target_m200_msun": 1e12}, COSMO)
    with pytest.raises(ValueError, match="refine_r200"):
        build.check({**CFG, "refine_r200": [60]}, COSMO)
    with pytest.raises(ValueError, match="factors.standard"):
        build.check({**CFG, "factors": {"standard": [2, 3]}}, COSMO)
    with pytest.raises(ValueError, match="missing keys"):
        build.check({k: v for k, v in CFG.items() if k != "seed"}, COSMO)
    with pytest.raises(ValueError, match="factors.high"):
        build.check({**CFG, "factors": {"standard": [2], "high": [3]}}, COSMO)
    with pytest.raises(ValueError, match="select_radii"):
        build.check({**CFG, "select_factors": [2], "select_radii": []}, COSMO)
    with pytest.raises(ValueError, match="search_radius"):
        build.check({**CFG, "select_factors": [2], "select_radii": [0.2]}, COSMO)
    with pytest.raises(ValueError, match="m200_tolerance"):
        build.check({**CFG, "m200_tolerance": 0.0}, COSMO)
    # a region that would not fit in the box with its margin is the whole periodic box
    big = np.ones((16,) * 3, bool) & zoom.sphere_mask(16)
    assert zoom.zoom_grids([big], [2], 16)[1] == Grid(1, 2, (0, 0, 0), (32, 32, 32))
    with pytest.raises(zoom.ZoomError, match="leaves the parent sphere"):
        zoom.zoom_grids([np.ones((16,) * 3, bool)], [2], 16)


def test_levels_are_dyadic():
    m1, m2 = np.ones((4,) * 3, bool), np.zeros((4,) * 3, bool)
    masks, factors = zoom.dyadic([m1, m2], [2, 8])
    assert factors == [2, 4, 8] and masks[0] is m1 and masks[1] is m2 and masks[2] is m2
    with pytest.raises(zoom.ZoomError, match="power of 2"):
        zoom.dyadic([m1], [3])
    assert zoom.dyadic([m1, m2], [2, 2]) == ([m1], [2])  # no further refinement inside


def test_high_zoom_keeps_the_standard_zooms_modes(small_zoom):
    """The `high` zoom (2, 8) is the `standard` one (2, 4) plus smaller-scale modes: its finest
    density contrast, averaged over each cell of the standard's finest level, equals the
    standard's there, up to the taper band's modes (between 1/4 and 3/4 of the 4x level's
    Nyquist wavenumber), which the 8x level draws in part from its own noise: measured 19% rms
    of the density contrast. Drawing the 8x level straight from the 2x one (no level of 4, as
    before zoom.dyadic) gives independent small scales: measured 89%."""
    CFG, masks = small_zoom
    std, _, _ = build.zoom_ics(CFG, masks, [2, 4], COSMO, gas=False)
    high, _, _ = build.zoom_ics(CFG, masks, [2, 8], COSMO, gas=False)
    gs, gh = std.grids[-1], high.grids[-1]
    assert gh.factor == 2 * gs.factor
    fine = high.fields[-1][:1]  # the density contrast
    n = [v // 2 for v in gh.shape]
    avg = fine.reshape(1, n[0], 2, n[1], 2, n[2], 2).mean(axis=(2, 4, 6))  # on the 4x grid
    lo_h = np.array(gh.lo) // 2
    lo = np.maximum(lo_h, gs.lo) + 8  # the common region, clear of both margins
    hi = np.minimum(lo_h + n, np.array(gs.lo) + gs.shape) - 8
    assert np.all(hi - lo >= 8)
    a = avg[(slice(None),) + tuple(slice(a0 - o, h - o) for a0, h, o in zip(lo, hi, lo_h))]
    b = std.fields[-1][:1][(slice(None),) + tuple(slice(a0 - o, h - o)
                                                   for a0, h, o in zip(lo, hi, gs.lo))]
    err = np.sqrt(((a - b) ** 2).sum(axis=0).mean() / (b ** 2).sum(axis=0).mean())
    assert err < 0.3, err


def test_selection_run_ids_trace_back_to_the_parent_cells():
    """A selection run refined twice (2 then 4) about the centre: unique lattice IDs, the finest
    particles where the config says, and each particle's parent cell (from its ID) the cell that
    holds its position at z_start (the Zel'dovich displacement is a small part of a cell)."""
    cfg = dict(box_mpc_h=96.0, n_parent=16, seed=3, z_start=Z, target_m200_msun=1e14,
               refine_r200=[3], factors={"standard": [2]}, search_radius=0.4,
               softening_fraction=0.025, B_comoving_gauss=1e-11, select_factors=[2, 4],
               select_radii=[0.6, 0.5], candidates=2, m200_tolerance=0.1, clean_r200=3.0,
               mask_dilation=1, merge_radius=1.0)
    build.check(cfg, COSMO)
    real, masks, st = build.parent(cfg, COSMO)
    assert [g.factor for g in real.grids] == [1, 2, 4]
    assert len(np.unique(st.ids)) == st.n
    m = np.unique(st.mass)
    assert len(m) == 3 and (st.mass == m[0]).sum() == masks[1].sum() * 64
    cells = cluster.parent_cells(st.ids, 16, 4)
    a = 1 / (1 + Z)
    q = st.pos / a * COSMO.h / 1000 + 48.0  # comoving Mpc/h from the box corner
    own = np.ravel_multi_index(tuple(np.floor(q / 6.0).astype(int).T % 16), (16,) * 3) + 1
    assert np.mean(own == cells) > 0.9


def test_the_first_qualifying_candidate_is_chosen():
    ok = {"qualifies": True, "reason": ""}
    bad = {"qualifies": False, "reason": "M200 = 1e14 Msun is -33.3% from the target"}
    assert build.choose([bad, ok], 3) == 1
    assert build.choose([bad], 3) is None
    with pytest.raises(ValueError, match="none of the 2 candidate halos.*candidate 1: M200"):
        build.choose([bad, bad], 2)
