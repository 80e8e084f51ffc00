"""Synthetic X-ray and radio emission (solver/analysis/emission.py, the paper's sec. 4.3) and the
SPH line-of-sight projection it uses (solver/analysis/projection.py)."""
import h5py
import numpy as np
import pytest
from astropy import constants as const
from astropy import units as u
from scipy.integrate import quad
from scipy.special import gamma as gamma_fn
from scipy.special import kv

from solver.analysis import emission as E
from solver.analysis.projection import column_kernel_table, pixel_centres, project
from solver.setups.lattice import cubic
from solver.units import COSMO, specific_energy, temperature

HFACT = 1.2
KPC = (1.0 * u.kpc).to_value(u.cm)
MP = const.m_p.cgs.value


def lattice(n, lo, hi, rho0):
    pos = cubic(n, lo, hi)
    vol = np.prod(np.subtract(hi, lo)) / len(pos)
    m = np.full(len(pos), rho0 * vol)
    return pos, m, np.full(len(pos), rho0), np.full(len(pos), HFACT * vol ** (1 / 3))


# ------------------------------------------------------------------------------ projection ----

def test_column_kernel_is_normalised():
    table = column_kernel_table()
    q = np.linspace(0.0, 2.0, len(table))
    assert table[0] == pytest.approx(3.0 / (2.0 * np.pi), rel=1e-10)  # int f dz / pi at R=0
    assert table[-1] == 0.0
    assert 2 * np.pi * np.trapezoid(table * q, q) == pytest.approx(1.0, abs=2e-6)


def test_projected_density_is_the_column_density():
    """A uniform lattice slab 1 x 1 x 0.5 (rho = 2): the projected rho is rho x depth along
    each line of sight (0.5 along z, 1 along x and y) inside the slab, away from its edges."""
    pos, m, rho, h = lattice((32, 32, 16), (0, 0, 0), (1, 1, 0.5), 2.0)
    c = np.array([0.5, 0.5, 0.25])
    edge = 2 * h[0] + 0.02
    for axis, depth, extent in (("xy", 0.5, (1, 1)), ("xz", 1.0, (1, 0.5)),
                                ("yz", 1.0, (1, 0.5))):
        img = project(pos, h, m / rho * rho, c, 1.2, 120, axis)  # 0.01 pixels
        xa, ya = pixel_centres(c, 1.2, 120, axis)
        inner = ((np.abs(ya - c["xyz".index(axis[1])]) < extent[1] / 2 - edge)[:, None]
                 & (np.abs(xa - 0.5) < extent[0] / 2 - edge)[None, :])
        err = np.abs(img[inner] / (2.0 * depth) - 1).max()
        assert err < 0.01, (axis, err)  # measured 2.9e-3 (h = 1.2 dx lattice sum)
        # the whole slab lies in the 1.2 x 1.2 map: its integral is the mass
        assert img.sum() * 0.01 ** 2 == pytest.approx(m.sum(), rel=1e-3)  # measured 1.0e-6


def test_projected_mass_with_small_h_and_depth_cut():
    """Random particles smaller than the pixels (the one-pixel floor keeps each integral) inside
    the map: sum_pixels I dA = sum_j m_j; the depth cut keeps only |z - zc| <= depth/2."""
    rng = np.random.default_rng(3)
    n = 20000
    pos = rng.uniform(-1.0, 1.0, (n, 3))
    m = rng.uniform(0.5, 1.5, n)
    h = rng.uniform(0.001, 0.02, n)  # pixel = 3 / 256 = 0.0117
    img = project(pos, h, m, np.zeros(3), 3.0, 256, "xz")
    area = (3.0 / 256) ** 2
    assert img.sum() * area == pytest.approx(m.sum(), rel=1e-3)
    cut = project(pos, h, m, np.zeros(3), 3.0, 256, "xz", depth=1.0)  # line of sight y
    assert cut.sum() * area == pytest.approx(m[np.abs(pos[:, 1]) <= 0.5].sum(), rel=1e-3)
    two = project(pos, h, np.column_stack([m, 2 * m]), np.zeros(3), 3.0, 256, "xz")
    assert np.allclose(two[0], img) and np.allclose(two[1], 2 * img)


# -------------------------------------------------------------- (a) isothermal sphere ----

def projected_isothermal(R, Rt):
    """int_{-Z}^{Z} dz (R^2 + z^2)^-2, Z = sqrt(Rt^2 - R^2): the projection of r^-4 truncated at
    Rt, = Z / (R^2 Rt^2) + arctan(Z / R) / R^3 (-> pi / 2R^3 for Rt -> inf)."""
    Z = np.sqrt(np.maximum(Rt ** 2 - R ** 2, 0.0))
    return Z / (R ** 2 * Rt ** 2) + np.arctan2(Z, R) / R ** 3


def test_isothermal_sphere_xray_profile():
    """rho = M / (4 pi Rt r^2) (r < Rt), T = 1e7 K: j_X = K0 r^-4, so I_X(R) = K0 x
    projected_isothermal(R, Rt). Equal-mass particles (M(<r) ~ r: r = Rt U, isotropic), the
    analytic density, h = 1.2 (m/rho)^(1/3). Annular means over the pixels of the three
    projections (xy, xz, yz) against the same means of the analytic map.

    Tolerance per annulus: (i) Monte Carlo noise: each particle adds w_j = j_X m/rho ~ rho_j to
    the annulus its projected radius falls in, so one projection's relative error is
    sqrt(sum w^2) / sum w over those particles, and the mean of three (correlated) projections
    has at most that; 4 of these allowed; (ii) the kernel's smoothing of I ~ R^-3: with the
    variance s^2 = <x^2> = 0.3 h^2 per axis of the M4 kernel, the bias is (s^2/2) lap(I) / I =
    4.5 x 0.3 (h/R)^2 = 1.35 (h/R)^2, h that at r = R (the densest gas on the line of sight, at
    least the one-pixel floor), doubled for the variation of h and higher orders."""
    rng = np.random.default_rng(7)
    n, Rt, M, T = 400_000, 1000.0, 1.0, 1e7  # kpc, 1e10 Msun: rho <= 1e-3 (the cut) for r > 0.28
    pix, width = 200, 2 * Rt  # 10 kpc pixels
    r = Rt * rng.uniform(0.0, 1.0, n)
    v = rng.normal(size=(n, 3))
    pos = r[:, None] * v / np.linalg.norm(v, axis=1)[:, None]
    rho = M / (4 * np.pi * Rt * r ** 2)
    m = np.full(n, M / n)
    h = HFACT * (m / rho) ** (1 / 3)
    uu = np.full(n, specific_energy(T))
    # K0 independently: n_e = rho / m_p (cm^-3) = ne_coeff r_kpc^-2, j_X = BREMS T^1/2 n_e^2
    ne_coeff = ((M * 1e10 * u.Msun / (4 * np.pi * Rt * u.kpc ** 3)).to_value(u.g / u.cm ** 3)
                / MP)
    K0 = E.BREMS * np.sqrt(T) * ne_coeff ** 2 * KPC  # erg/s/cm^2 per kpc^-3 of the geometry
    x, y = pixel_centres(np.zeros(3), width, pix, "xy")
    Rpix = np.hypot(x[None, :], y[:, None])
    exact = K0 * projected_isothermal(Rpix, Rt)
    edges = np.geomspace(0.1 * Rt, 0.8 * Rt, 13)
    rings = [(Rpix >= a) & (Rpix < b) for a, b in zip(edges[:-1], edges[1:])]
    got = np.zeros(len(rings))
    noise = np.zeros(len(rings))
    for axis in ("xy", "xz", "yz"):
        img = E.intensity_maps(pos, h, m, rho, uu, np.zeros((n, 3)), np.zeros(3), width, pix,
                               axis)["I_X"]
        a, b, _ = (0, 1, 2) if axis == "xy" else (0, 2, 1) if axis == "xz" else (1, 2, 0)
        Rp = np.hypot(pos[:, a], pos[:, b])
        for k, ring in enumerate(rings):
            got[k] += img[ring].mean() / 3
            inside = (Rp >= edges[k]) & (Rp < edges[k + 1])
            noise[k] = max(noise[k], np.sqrt(np.sum(rho[inside] ** 2)) / np.sum(rho[inside]))
    want = np.array([exact[ring].mean() for ring in rings])
    Rm = np.sqrt(edges[:-1] * edges[1:])
    h_R = np.maximum(HFACT * (4 * np.pi * Rt * Rm ** 2 / n) ** (1 / 3), width / pix)
    tol = 4 * noise + 2 * 1.35 * (h_R / Rm) ** 2
    err = got / want - 1
    assert np.all(np.abs(err) < tol), np.column_stack([Rm, err, noise, tol])
    # measured: errors +0.3..+1.3 per cent inside 0.25 Rt (the smoothing bias 1.35 (h/R)^2 is
    # +1.1% at 0.11 Rt, where h is the 10 kpc pixel floor), -0.4..+0.7 per cent further out;
    # noise 0.5-1.1 per cent; tolerances 2.6-6.8 per cent.
    # The truncation is resolved: beyond 0.5 Rt the untruncated pi / 2R^3 is off by more.
    outer = Rm > 0.5 * Rt
    untruncated = np.pi / 2 / Rm ** 3 / projected_isothermal(Rm, Rt) - 1
    assert np.all(np.abs(untruncated[outer]) > tol[outer]), (untruncated, tol)


# ------------------------------------------------------------------------------ (b) cuts ----

def test_cuts_remove_exactly_the_cold_and_the_dense_particles():
    T_cut = 10 ** 5.2
    rho_sf = (0.01 * u.Msun / u.pc ** 3).to_value(u.g / u.cm ** 3)
    rho_sf_code = rho_sf / (1e10 * u.Msun / u.kpc ** 3).to_value(u.g / u.cm ** 3)
    assert E.RHO_SF == pytest.approx(rho_sf_code, rel=1e-12)
    T = np.array([T_cut * (1 - 1e-6), T_cut * (1 + 1e-6), 1e7, 1e7, 1e7, 1e4])
    rho = np.array([1e-4, 1e-4, rho_sf_code * (1 - 1e-6), rho_sf_code * (1 + 1e-6), 1e-2, 1e-2])
    keep = np.array([False, True, True, False, False, False])
    uu = specific_energy(1.0) * T  # u is linear in T
    assert np.array_equal(temperature(uu) >= T_cut, T >= T_cut)
    jx = E.xray_emissivity(rho, uu)
    jr = E.synchrotron_emissivity(rho, uu, np.full(6, 1e-6 / E.GAUSS))
    for j in (jx, jr):
        assert np.array_equal(j > 0, keep) and np.all(j[~keep] == 0.0)
    # without the cuts every particle emits
    assert np.all(E.xray_emissivity(rho, uu, cuts=False) > 0)
    # in a map: the cut particles add nothing
    rng = np.random.default_rng(1)
    n = 3000
    pos = rng.normal(0, 100, (n, 3))
    h = np.full(n, 30.0)
    rho = 10 ** rng.uniform(-5, -2, n)
    uu = specific_energy(1.0) * 10 ** rng.uniform(4, 8, n)
    B = rng.normal(0, 1e-6 / E.GAUSS, (n, 3))
    m = np.full(n, 1e-3)
    full = E.intensity_maps(pos, h, m, rho, uu, B, np.zeros(3), 800, 64, "yz")
    k = E.emitting(rho, temperature(uu))
    assert 0.2 < k.mean() < 0.8
    kept = E.intensity_maps(pos[k], h[k], m[k], rho[k], uu[k], B[k], np.zeros(3), 800, 64, "yz")
    for key in ("I_X", "I_R"):
        assert np.allclose(full[key], kept[key], rtol=1e-12, atol=0)


# ------------------------------------------------------------------------ (c) the fit ----

def test_power_law_fit_recovers_slope():
    """I_R = A I_X^b x 10^N(0, 0.2 dex): the OLS slope is b within its standard error (3 sigma),
    and the quoted errors are right (their spread over 300 realisations)."""
    rng = np.random.default_rng(11)
    b, logA, sig, n = 0.95, -12.0, 0.2, 4000
    slopes, errs = [], []
    for k in range(300):
        ix = 10 ** rng.uniform(-8, -3, n)
        ir = 10 ** (logA + b * np.log10(ix) + rng.normal(0, sig, n))
        fit = E.fit_power_law(ix, ir)
        slopes.append(fit["slope"])
        errs.append(fit["slope_err"])
    slopes, errs = np.array(slopes), np.array(errs)
    assert abs(slopes[0] - b) < 3 * errs[0]
    expected = sig / (np.sqrt(n) * 5 / np.sqrt(12))  # sigma / (sqrt(n) std(log I_X))
    assert errs.mean() == pytest.approx(expected, rel=0.02)
    assert slopes.std() == pytest.approx(errs.mean(), rel=0.15)  # 300 draws: 4% error on a std
    assert abs(slopes.mean() - b) < 4 * errs.mean() / np.sqrt(300)
    # pixels with zero radio or X-ray are dropped; the faint subset is I_X <= 1e-4
    ix[:100] = 0.0
    ir[100:150] = 0.0
    fit = E.fit_power_law(ix, ir)
    assert fit["n_pixels"] == n - 150
    assert fit["intercept"] == pytest.approx(logA, abs=5 * fit["intercept_err"])
    faint = E.fit_power_law(ix, ir, ix_max=1e-4)
    assert faint["n_pixels"] == int(((ix > 0) & (ir > 0) & (ix <= 1e-4)).sum())
    assert abs(faint["slope"] - b) < 3 * faint["slope_err"]


# -------------------------------------------------------------- (d) synchrotron slab ----

def hand_synchrotron(rho_code, T, B_gauss, nu=1.4e9, p=2.2):
    """Eqs 11-14 by hand in plain cgs floats; e in esu from the SI charge (e^2 / 4 pi eps0)."""
    e = np.sqrt((const.e.si ** 2 / (4 * np.pi * const.eps0)).to_value(u.erg * u.cm))
    me, c, kB = const.m_e.to_value(u.g), const.c.to_value(u.cm / u.s), const.k_B.cgs.value
    ne = (rho_code * 1e10 * u.Msun / u.kpc ** 3).to_value(u.g / u.cm ** 3) / MP
    C = 3e-3 * ne * kB * T / (me * c ** 2)  # eq. 13 as printed
    return (np.sqrt(3) * e ** 3 * C * B_gauss / (me * c ** 2 * (p + 1))
            * (2 * np.pi * me * c * nu / (3 * e * B_gauss)) ** (-(p - 1) / 2)
            * gamma_fn(p / 4 + 19 / 12) * gamma_fn(p / 4 - 1 / 12))


@pytest.mark.parametrize("B_gauss", [1e-6, 3e-6])
def test_synchrotron_coefficient_is_the_power_law_integral(B_gauss):
    """Eq. 14 against its derivation: the single-electron spectrum (Rybicki & Lightman 1979,
    eqs 6.17-6.18, per Hz, pitch angle 90 deg) P_nu = sqrt(3) e^3 B F(nu / nu_c) / (m_e c^2),
    nu_c = 3 gamma^2 e B / (4 pi m_e c), F(x) = x int_x^inf K_5/3, integrated numerically over
    N(gamma) = gamma^-p (C = 1). They agree to the quadrature's accuracy (2e-8 measured; 1e-6
    allowed), where a 2 pi (per omega against per Hz) would be 3x off."""
    e = const.e.esu.value
    me, c, p, nu = const.m_e.cgs.value, const.c.cgs.value, E.P_INDEX, 1.4e9
    a = nu / (3 * e * B_gauss / (4 * np.pi * me * c))  # nu / nu_c = a / gamma^2

    def F(x):  # below t = 1 in ln t, where K_5/3 ~ t^-5/3 is steep
        head = quad(lambda s: kv(5 / 3, np.exp(s)) * np.exp(s), np.log(x), 0.0)[0] if x < 1 else 0
        return x * (head + quad(lambda t: kv(5 / 3, t), max(x, 1.0), np.inf)[0])

    # gamma = sqrt(a / x): N dgamma = (a / x)^(-p/2) sqrt(a) x^(-3/2) dx / 2
    integral = quad(lambda x: F(x) * (a / x) ** (-p / 2) * 0.5 * np.sqrt(a) * x ** -1.5,
                    1e-10, 60, limit=400, points=[1e-6, 1e-3, 0.1, 1, 5])[0]
    j = np.sqrt(3) * e ** 3 * B_gauss / (me * c ** 2) * integral
    assert E.synchrotron_coefficient(nu, p) * B_gauss ** ((p + 1) / 2) == pytest.approx(j,
                                                                                      rel=1e-6)


def test_synchrotron_slab():
    """A uniform lattice slab (400 x 400 x 100 kpc, n_e = 1e-3 cm^-3, T = 5e7 K) in a uniform
    field B = (1, 2, 0.5) muG: j_R against eqs 11-14 by hand, and I_R = j_R x 100 kpc."""
    rho0 = 1e-3 * MP / (1e10 * u.Msun / u.kpc ** 3).to_value(u.g / u.cm ** 3)
    pos, m, rho, h = lattice((64, 64, 16), (0, 0, 0), (400, 400, 100), rho0)
    n, T = len(pos), 5e7
    uu = np.full(n, specific_energy(T))
    Bg = np.array([1.0, 2.0, 0.5]) * 1e-6
    gauss_per_code = np.sqrt(8 * np.pi * 0.5 * (1e10 * u.Msun * (u.km / u.s) ** 2 / u.kpc ** 3)
                             .to_value(u.erg / u.cm ** 3))
    B = np.tile(Bg / gauss_per_code, (n, 1))
    for axis, bperp in (("xy", np.hypot(1, 2)), ("xz", np.hypot(1, 0.5)),
                        ("yz", np.hypot(2, 0.5))):
        assert E.b_perp(B, axis)[0] * E.GAUSS == pytest.approx(bperp * 1e-6, rel=1e-12)
        j = E.synchrotron_emissivity(rho, uu, E.b_perp(B, axis))
        hand = hand_synchrotron(rho0, T, bperp * 1e-6)
        assert np.allclose(j, hand, rtol=1e-6), (j[0], hand)
    # the general C of eq. 12 (p = 2.2, gamma_min = 1, 1% of 3/2 n_e kT) is eq. 13's 3e-3
    assert E.relativistic_normalisation(1.0, 1.0) / E.KT_OVER_MEC2 == pytest.approx(3e-3)
    # 1.58e-40 erg/s/cm^3/Hz here (module and hand agree to 2e-10); the paper's centre
    # (n_e ~ 1e-2 cm^-3, 2.5 muG, 1e7 K) gives 3.8e-40
    maps = E.intensity_maps(pos, h, m, rho, uu, B, np.array([200.0, 200.0, 50.0]), 200.0, 64,
                            "xy")
    jr = hand_synchrotron(rho0, T, np.hypot(1, 2) * 1e-6)
    jx = E.xray_emissivity(rho[:1], uu[:1])[0]
    err_r = np.abs(maps["I_R"] / (jr * 100 * KPC) - 1).max()
    err_x = np.abs(maps["I_X"] / (jx * 100 * KPC) - 1).max()
    assert err_r < 0.01 and err_x < 0.01, (err_r, err_x)  # measured 7e-5


# ------------------------------------------------------------------------ (e) units ----

def test_unit_conversions():
    # density: 1e10 Msun / kpc^3 in g/cm^3, by astropy and by hand
    rho = (1e10 * u.Msun / u.kpc ** 3).to_value(u.g / u.cm ** 3)
    assert E.RHO_CGS == pytest.approx(rho, rel=1e-12)
    assert E.RHO_CGS == pytest.approx(1e10 * 1.98841e33 / 3.085677581e21 ** 3, rel=1e-4)
    assert E.number_density(1.0) == pytest.approx(rho / MP, rel=1e-12)
    # B: code units have magnetic pressure B^2/2 = B_G^2 / 8 pi in erg/cm^3
    p_unit = (1e10 * u.Msun * (u.km / u.s) ** 2 / u.kpc ** 3).to_value(u.erg / u.cm ** 3)
    assert COSMO.magnetic_field_gauss ** 2 / (8 * np.pi) == pytest.approx(0.5 * p_unit, rel=1e-12)
    assert E.GAUSS == COSMO.magnetic_field_gauss
    assert COSMO.to_code(1 * u.uG) * E.GAUSS == pytest.approx(1e-6, rel=1e-12)
    # T from u: u = k T / ((gamma - 1) mu m_p), mu = 1/2
    u_code = (const.k_B * 1e7 * u.K / (2 / 3 * 0.5 * const.m_p)).to_value((u.km / u.s) ** 2)
    assert temperature(u_code) == pytest.approx(1e7, rel=1e-12)
    # eq. 9's coefficient through SI charges, and R&L's rounded 1.4e-27 (eq. 5.15b)
    e2 = (const.e.si ** 2 / (4 * np.pi * const.eps0)).to_value(u.erg * u.cm)
    me, c, kB = const.m_e.to_value(u.g), const.c.to_value(u.cm / u.s), const.k_B.cgs.value
    brems = (np.sqrt(2 * np.pi * kB / (3 * me)) * 32 * np.pi * e2 ** 3
             / (3 * const.h.cgs.value * me * c ** 3))
    assert E.BREMS == pytest.approx(brems, rel=1e-9)
    assert E.BREMS == pytest.approx(1.4e-27, rel=0.02)
    # footnote 1: f = pi r_beam^2 / (4 pi D^2) with r_beam = D x 5 arcsec; D cancels
    theta = (5 * u.arcsec).to_value(u.rad)
    assert E.beam_flux_factor() == pytest.approx(theta ** 2 / 4, rel=1e-8)
    assert E.beam_flux_factor(distance_mpc=10.0) == pytest.approx(E.beam_flux_factor())


# ---------------------------------------------------------------- the snapshot driver ----

def test_emission_tables(tmp_path):
    """A small synthetic snapshot (isothermal gas sphere in a DM sphere): keys, shapes, units,
    L_X500 = the emissivity summed inside r500, and the fits table."""
    rng = np.random.default_rng(5)
    ng, nd, Rt = 20000, 20000, 1500.0
    def sphere(n, mtot):
        r = Rt * rng.uniform(0, 1, n)
        v = rng.normal(size=(n, 3))
        return r[:, None] * v / np.linalg.norm(v, axis=1)[:, None], np.full(n, mtot / n)
    pos, m = sphere(ng, 100.0)  # 1e12 Msun of gas, 7e12 Msun of dark matter
    r = np.linalg.norm(pos, axis=1)
    rho = 100.0 / (4 * np.pi * Rt * r ** 2)
    uu = np.full(ng, specific_energy(3e7))
    B = rng.normal(0, 1e-6, (ng, 3)) / E.GAUSS * np.sqrt(rho / rho.max())[:, None]
    dpos, dm = sphere(nd, 700.0)
    path = tmp_path / "snap.h5"
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs.update({"Redshift": 0.0, "Gamma": 5 / 3})
        f.create_group("Units").attrs.update(COSMO.snapshot_attrs)
        f.create_group("Parameters").attrs["scheme"] = "cleaned"
        g = f.create_group("PartType0")
        for k, v in (("Coordinates", pos), ("Masses", m), ("Density", rho),
                     ("InternalEnergy", uu), ("SmoothingLength", HFACT * (m / rho) ** (1 / 3)),
                     ("MagneticField", B)):
            g[k] = v
        f.create_group("PartType1").update({"Coordinates": dpos, "Masses": dm})
    maps, meta, fits = E.emission_tables(path, np.zeros(3), pixels=128)
    assert set(maps) == {f"I_{q}_{a}" for q in "XR" for a in ("xy", "xz", "yz")}
    assert all(v.shape == (128, 128) for v in maps.values())
    assert list(fits.columns[:6]) == ["projection", "line_of_sight", "subset", "slope",
                                     "intercept", "n_pixels"]
    assert len(fits) == 6 and set(fits.subset) == {"all", "faint"}
    assert meta["peak_I_X_xy"] > E.IX_FAINT  # so the faint subset excises the centre
    n_all = fits[fits.subset == "all"].n_pixels.to_numpy()
    n_faint = fits[fits.subset == "faint"].n_pixels.to_numpy()
    assert np.all(n_faint < n_all) and np.all(n_faint > 0.9 * n_all)
    # isothermal gas, B ~ rho^0.5: j_R ~ C B^1.6 ~ rho^1.8, j_X ~ rho^2: slope near 0.9
    assert np.all((fits.slope > 0.7) & (fits.slope < 1.1)), fits
    # r500 of M(<r) = 800 (r / Rt) (1e10 Msun): 500 rho_c (4 pi / 3) r^3 = 800 r / Rt
    from solver.cosmology import Cosmology
    r500 = np.sqrt(800.0 / Rt / (500 * Cosmology().rho_crit(0.0) * 4 * np.pi / 3))
    assert meta["r500_kpc"] == pytest.approx(r500, rel=0.02)  # measured -6e-4
    inside = r < meta["r500_kpc"]
    lx = np.sum(E.xray_emissivity(rho[inside], uu[inside]) * m[inside] / rho[inside]) * KPC ** 3
    assert meta["L_X500_erg_s"] == pytest.approx(lx, rel=1e-10)
    assert fits.L_X500.iloc[0] == meta["L_X500_erg_s"]
    # the xy map integrates to the luminosity of the emitting gas inside the map's cube
    sel = np.all(np.abs(pos) <= 1450, axis=1)
    ltot = np.sum(E.xray_emissivity(rho[sel], uu[sel]) * m[sel] / rho[sel]) * KPC ** 3
    assert maps["I_X_xy"].sum() * (2900 / 128 * KPC) ** 2 == pytest.approx(ltot, rel=0.02)  # -7e-5
    # no centre: the shrinking-sphere centre; a given r500; one projection
    maps, meta, fits = E.emission_tables(path, None, r500_kpc=100.0, pixels=32,
                                         projections=("xz",))
    assert set(maps) == {"I_X_xz", "I_R_xz"} and len(fits) == 2
    assert np.linalg.norm(meta["centre_kpc"]) < 5.0 and meta["r500_kpc"] == 100.0  # 0.5 kpc
    inside = r < 100.0
    lx = np.sum(E.xray_emissivity(rho[inside], uu[inside]) * m[inside] / rho[inside]) * KPC ** 3
    assert meta["L_X500_erg_s"] == pytest.approx(lx, rel=5e-3)  # measured 2e-5 (the centre)
