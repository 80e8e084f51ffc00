"""Synthetic X-ray and radio emission of the cluster (the paper's sec. 4.3, Fig. 11), in cgs.

Gas: fully ionised hydrogen (Z = 1, n_e = n_i = rho / m_p, mean molecular weight 1/2, T from
``solver.units.temperature``); particles in the code units of ``solver.units.COSMO`` (kpc,
1e10 Msun, km/s; B in code units, ``COSMO.magnetic_field_gauss`` gauss each). Physical
constants from astropy.constants (Gaussian cgs: e in esu), Gamma from scipy.special.

Thermal bremsstrahlung, bolometric (eq. 9; Rybicki & Lightman 1979 eq. 5.15a), erg s^-1 cm^-3:

    j_X = (2 pi k_B T_e / 3 m_e)^(1/2) (2^5 pi e^6 / 3 h m_e c^3) Z^2 n_e n_i g_B,   g_B = 1,
        = 1.4e-27 T^(1/2) n_e n_i.

Only particles with T >= 10^5.2 K (fully ionised) and rho <= 0.01 Msun/pc^3 (below the star
formation threshold; Cox et al. 2006, Geng et al. 2012) emit (``emitting``); the same cuts are
applied to the radio emission (the paper states them for the X-rays; the relativistic
electrons are tied to the same hot, diffuse gas -- ``cuts_radio=False`` switches them off).

X-ray intensity (eq. 10), erg s^-1 cm^-2 (the column integral, as the paper: no 1/4 pi sr):

    I_X = int j_X ds.

Relativistic electrons (eqs 11-13): n_re(gamma) dgamma = C gamma^-p dgamma (gamma >= gamma_min
= 1, the lower limit of eq. 12), p = 2.2, with energy density E_re = C m_e c^2 gamma_min^(2-p) /
(p - 2) equal to 1 per cent of the electrons' thermal energy density (3/2) n_e k_B T_e:

    C = (p - 2) gamma_min^(p-2) 0.01 (3/2) n_e k_B T_e / (m_e c^2)
      = 3e-3 n_e k_B T_e / (m_e c^2)     (eq. 13, for p = 2.2, gamma_min = 1),    cm^-3.

(Eq. 13's 3e-3 = 0.2 x 0.01 x 3/2 fixes the "thermal energy density" as the electrons',
3/2 n_e k T, not the gas's 3 n_e k T.)

Synchrotron emissivity at nu = 1.4 GHz (eq. 14; Rybicki & Lightman eq. 6.36 per unit nu),
erg s^-1 cm^-3 Hz^-1:

    j_R = sqrt(3) e^3 C B_perp / (m_e c^2 (p + 1)) (2 pi m_e c nu / (3 e B_perp))^(-(p-1)/2)
          Gamma(p/4 + 19/12) Gamma(p/4 - 1/12),

B_perp the field perpendicular to the line of sight (the two components in the image plane).
(The extracted text reads "m_e c 2 pi nu": it is m_e c x 2 pi nu, the dimensionless
omega / omega_B of R&L; m_e c^2 pi nu would not be dimensionless.) So j_R ~ C B_perp^((p+1)/2).

Radio intensity (eq. 15), erg s^-1 cm^-2 Hz^-1 (no 1/4 pi sr; 1 Jy = 1e-23 of these, the units
of the paper's contours 1e4-1e6 Jy -- "independent of the distance"):

    I_R = int j_R ds.

No distance or redshift enters I_X or I_R. The paper's footnote 1 flux per beam is
f I_R with f = pi r_beam^2 / (4 pi D^2), r_beam the beam radius at distance D: with r_beam = D
theta the distance cancels, f = theta^2 / 4 (``beam_flux_factor``; theta = 5 arcsec, the VLA B
array at 1.4 GHz, D = 99 Mpc for Coma is then immaterial). A surface brightness per arcsec^2
would be I_R / (4 pi sr) (``meta['jansky_arcsec2_per_I_R']``).

Maps: 256 x 256 pixels of 2.9 Mpc x 2.9 Mpc, depth 2.9 Mpc, in the xy, xz and yz planes
(lines of sight z, y, x), by SPH projection (``projection.project``).

Point-by-point comparison (eqs 16-17): the least-squares (ordinary, log I_R on log I_X) fit

    log10 I_R = log10 A + b log10 I_X

over every pixel with I_X > 0 and I_R > 0 ("all"), and over those with I_X <= 1e-4 erg s^-1
cm^-2 ("faint": the paper's centre-excised fit). The intercept log10 A is for I_X in
erg s^-1 cm^-2 and I_R in erg s^-1 cm^-2 Hz^-1.

L_X,500 = sum_j j_X,j m_j / rho_j over the gas inside r500 (erg s^-1), r500 the radius within
which the mean density of all the matter is 500 rho_crit(z) (``halos.spherical_overdensity``).
"""
import functools
from collections import namedtuple

import h5py
import numpy as np
import pandas as pd
from astropy import constants as const
from astropy import units as u
from scipy.special import gamma as gamma_fn

from .. import io
from ..cosmology import Cosmology
from ..units import COSMO, temperature
from . import halos
from .projection import image_axes, project

# --- unit conversions (code units of COSMO -> cgs) ----------------------------------------------
KPC_CM = float((1.0 * u.kpc).to_value(u.cm))
RHO_CGS = float((COSMO.mass / COSMO.length ** 3).to_value(u.g / u.cm ** 3))  # g/cm^3 per code
GAUSS = COSMO.magnetic_field_gauss  # gauss per code unit of B
M_P = float(const.m_p.cgs.value)
# Gaussian-cgs gauss as a unit astropy decomposes with the esu (astropy's u.G is SI's 1e-4 T)
GAUSS_CGS = u.g ** 0.5 * u.cm ** -0.5 * u.s ** -1

# --- the paper's choices --------------------------------------------------------------------------
T_MIN = 10.0 ** 5.2  # K: fully ionised above
RHO_SF = float((0.01 * u.Msun / u.pc ** 3 / (COSMO.mass / COSMO.length ** 3)).decompose())
NU_RADIO = 1.4e9  # Hz
P_INDEX = 2.2
CR_FRACTION = 0.01  # E_re / (3/2 n_e k T)
GAMMA_MIN = 1.0
IX_FAINT = 1e-4  # erg/s/cm^2: upper limit of the centre-excised fit
PIXELS = 256
WIDTH_KPC = 2900.0
PROJECTIONS = ("xy", "xz", "yz")
DELTA_500 = 500.0

# eq. 9 with g_B = Z = 1: j_X = BREMS * T^(1/2) n_e n_i   [erg s^-1 cm^3 K^-1/2]
BREMS = float(((2.0 * np.pi * const.k_B / (3.0 * const.m_e)) ** 0.5
               * 2 ** 5 * np.pi * const.e.esu ** 6 / (3.0 * const.h * const.m_e * const.c ** 3)
               ).to_value(u.erg * u.cm ** 3 / u.s / u.K ** 0.5))
KT_OVER_MEC2 = float((const.k_B * u.K / (const.m_e * const.c ** 2)).decompose())  # per K


def number_density(rho):
    """n_e = n_i = rho / m_p (cm^-3) of code density rho (fully ionised hydrogen)."""
    return np.asarray(rho, float) * (RHO_CGS / M_P)


def emitting(rho, T):
    """The paper's cuts: T >= 10^5.2 K and rho <= 0.01 Msun/pc^3 (rho in code units)."""
    return (np.asarray(T) >= T_MIN) & (np.asarray(rho) <= RHO_SF)


def xray_emissivity(rho, u_code, gamma=5.0 / 3.0, cuts=True):
    """Bolometric bremsstrahlung emissivity j_X (eq. 9), erg s^-1 cm^-3, of gas of code density
    rho and specific energy u_code; zero outside the cuts (``emitting``) if ``cuts``."""
    T = temperature(u_code, gamma)
    n = number_density(rho)
    j = BREMS * np.sqrt(T) * n * n
    return np.where(emitting(rho, T), j, 0.0) if cuts else j


def relativistic_normalisation(n_e, T, p=P_INDEX, fraction=CR_FRACTION, gamma_min=GAMMA_MIN):
    """C (cm^-3) of eqs 12-13: E_re = C m_e c^2 gamma_min^(2-p)/(p-2) = fraction (3/2) n_e k T."""
    return (p - 2.0) * gamma_min ** (p - 2.0) * fraction * 1.5 * np.asarray(n_e) \
        * KT_OVER_MEC2 * np.asarray(T)


@functools.lru_cache(maxsize=None)
def synchrotron_coefficient(nu=NU_RADIO, p=P_INDEX):
    """K with j_R = K C B_perp^((p+1)/2) (eq. 14), C in cm^-3, B_perp in gauss, j_R in
    erg s^-1 cm^-3 Hz^-1."""
    e, me, c = const.e.esu, const.m_e, const.c
    C, B, nu_q = 1.0 / u.cm ** 3, 1.0 * GAUSS_CGS, nu * u.Hz
    j = (np.sqrt(3.0) * e ** 3 * C * B / (me * c ** 2 * (p + 1.0))
         * (2.0 * np.pi * me * c * nu_q / (3.0 * e * B)).decompose() ** (-(p - 1.0) / 2.0)
         * gamma_fn(p / 4.0 + 19.0 / 12.0) * gamma_fn(p / 4.0 - 1.0 / 12.0))
    return float(j.to_value(u.erg / u.s / u.cm ** 3 / u.Hz))


def b_perp(B, axis):
    """|B| in the image plane 'xy', 'xz' or 'yz' (perpendicular to the line of sight), in the
    units of B (N, 3)."""
    a, b, _ = image_axes(axis)
    B = np.asarray(B, float)
    return np.hypot(B[:, a], B[:, b])


def synchrotron_emissivity(rho, u_code, B_perp_code, gamma=5.0 / 3.0, nu=NU_RADIO, p=P_INDEX,
                           fraction=CR_FRACTION, gamma_min=GAMMA_MIN, cuts=True):
    """Synchrotron emissivity j_R (eqs 11-14), erg s^-1 cm^-3 Hz^-1, of gas of code density rho,
    specific energy u_code and code field B_perp_code perpendicular to the line of sight; zero
    outside the cuts if ``cuts``."""
    T = temperature(u_code, gamma)
    C = relativistic_normalisation(number_density(rho), T, p, fraction, gamma_min)
    bp = np.abs(np.asarray(B_perp_code, float)) * GAUSS
    j = synchrotron_coefficient(float(nu), float(p)) * C * bp ** ((p + 1.0) / 2.0)
    return np.where(emitting(rho, T), j, 0.0) if cuts else j


def intensity_maps(pos, h, mass, rho, u_code, B, centre, width=WIDTH_KPC, pixels=PIXELS,
                   axis="xy", depth=None, gamma=5.0 / 3.0, cuts_radio=True, **radio):
    """{'I_X': erg s^-1 cm^-2 (eq. 10), 'I_R': erg s^-1 cm^-2 Hz^-1 (eq. 15)} [pixels, pixels]
    maps of the gas (code units; pos, centre, width, depth in kpc) in the image plane ``axis``
    (depth None: the width, as the paper's cube); ``radio`` passes nu, p, fraction, gamma_min."""
    vol = np.asarray(mass, float) / np.asarray(rho, float)  # kpc^3
    jx = xray_emissivity(rho, u_code, gamma)
    jr = synchrotron_emissivity(rho, u_code, b_perp(B, axis), gamma, cuts=cuts_radio, **radio)
    img = project(pos, h, np.column_stack([vol * jx, vol * jr]), centre, width, pixels, axis,
                  depth=width if depth is None else depth)
    return {"I_X": img[0] * KPC_CM, "I_R": img[1] * KPC_CM}


def fit_power_law(I_X, I_R, ix_max=None):
    """Least-squares fit of log10 I_R = log10 A + b log10 I_X (eq. 17) over the pixels with
    I_X > 0, I_R > 0 (and I_X <= ix_max if given): dict slope, intercept (log10 A), n_pixels,
    slope_err, intercept_err (the standard errors of ordinary least squares), r."""
    x, y = np.ravel(I_X), np.ravel(I_R)
    ok = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if ix_max is not None:
        ok &= x <= ix_max
    n = int(ok.sum())
    if n < 3:
        nan = float("nan")
        return {"slope": nan, "intercept": nan, "n_pixels": n, "slope_err": nan,
                "intercept_err": nan, "r": nan}
    from scipy.stats import linregress  # here: scipy.stats takes 0.7 s to import
    fit = linregress(np.log10(x[ok]), np.log10(y[ok]))
    return {"slope": float(fit.slope), "intercept": float(fit.intercept), "n_pixels": n,
            "slope_err": float(fit.stderr), "intercept_err": float(fit.intercept_stderr),
            "r": float(fit.rvalue)}


def xray_luminosity(pos, mass, rho, u_code, centre, radius, gamma=5.0 / 3.0):
    """Bolometric L_X (erg/s) of the gas within ``radius`` (kpc) of ``centre``: sum j_X m/rho."""
    d = np.linalg.norm(np.asarray(pos, float) - np.asarray(centre, float), axis=1)
    inside = d < radius
    jx = xray_emissivity(np.asarray(rho)[inside], np.asarray(u_code)[inside], gamma)
    vol = np.asarray(mass)[inside] / np.asarray(rho)[inside] * KPC_CM ** 3
    return float(np.sum(jx * vol))


def r500(pos, mass, centre, redshift, cosmology=None):
    """(r500 kpc, M500 in 1e10 Msun) about ``centre`` of all the matter (pos, mass: every
    species), 500 times the critical density at ``redshift``."""
    cosmo = cosmology or Cosmology()
    return halos.spherical_overdensity(pos, mass, centre, cosmo.rho_crit(redshift), DELTA_500)


def beam_flux_factor(theta_arcsec=5.0, distance_mpc=99.0):
    """The paper's footnote 1: f = pi r_beam^2 / (4 pi D^2), r_beam = D tan(theta) the beam radius
    (theta the angular resolution taken as the beam radius); flux per beam = f I_R. D cancels
    (f = tan(theta)^2 / 4); it is kept to show the assumption."""
    D = distance_mpc * KPC_CM * 1e3
    r_beam = D * np.tan(np.deg2rad(theta_arcsec / 3600.0))
    return float(np.pi * r_beam ** 2 / (4.0 * np.pi * D ** 2))


EmissionTables = namedtuple("EmissionTables", "maps meta fits")


def _read_gas(path):
    with h5py.File(path, "r") as f:
        units = dict(f["Units"].attrs)
        for key, ref in COSMO.snapshot_attrs.items():
            if key in units and not np.isclose(units[key], ref, rtol=1e-6):
                raise ValueError(f"{path}: {key} = {units[key]}, not the cosmological units "
                                 f"({ref})")
        hdr = f["Header"].attrs
        g = f["PartType0"]
        gas = {k: g[name][...] for k, name in (
            ("pos", "Coordinates"), ("mass", "Masses"), ("rho", "Density"),
            ("u", "InternalEnergy"), ("h", "SmoothingLength"))}
        gas["B"] = g["MagneticField"][...] if "MagneticField" in g else np.zeros_like(gas["pos"])
        dm_pos = f["PartType1/Coordinates"][...] if "PartType1" in f else np.zeros((0, 3))
        dm_mass = f["PartType1/Masses"][...] if "PartType1" in f else np.zeros(0)
        info = {"redshift": float(hdr.get("Redshift", 0.0)), "gamma": float(hdr["Gamma"])}
    return gas, dm_pos, dm_mass, info


def _centre(pos_all, m_all, dm_pos, dm_mass):
    """Shrinking-sphere centre of all the matter (the default when no centre is given), started
    at the centre of mass of the finest dark matter (a zoom's halo; all the matter if none)."""
    start = None
    if len(dm_mass):
        fine = np.isclose(dm_mass, dm_mass.min(), rtol=1e-6)
        start = np.average(dm_pos[fine], axis=0, weights=dm_mass[fine])
    return halos.shrinking_sphere_centre(pos_all, m_all, start=start)


def emission_tables(snapshot_path, centre_kpc=None, r500_kpc=None, pixels=PIXELS,
                    width_kpc=WIDTH_KPC, depth_kpc=None, projections=PROJECTIONS):
    """The sec. 4.3 products of a cosmological snapshot (physical kpc, z from its header).

    centre_kpc (3,): the map and r500 centre (None: the shrinking-sphere centre of all the
    matter); r500_kpc: None computes it (all species, 500 rho_crit(z) of the run's cosmology);
    depth_kpc: None = width_kpc (the paper's 2.9 Mpc cube).

    Returns EmissionTables(maps, meta, fits):
      maps: {'I_X_xy', 'I_R_xy', ... per projection}: [pixels, pixels] arrays, I_X in
            erg s^-1 cm^-2, I_R in erg s^-1 cm^-2 Hz^-1 (first array axis the image's second
            coordinate: 'xz' maps are [z, x]);
      meta: units, centre, extents, pixel size, depth, redshift, r500, M500, L_X500, the radio
            parameters, the cuts, peak intensities and conversion factors;
      fits: DataFrame, one row per projection and subset ('all', 'faint': I_X <= 1e-4):
            projection, line_of_sight, subset, slope, intercept, n_pixels, slope_err,
            intercept_err, r, L_X500 (erg/s), r500_kpc.
    """
    gas, dm_pos, dm_mass, info = _read_gas(snapshot_path)
    pos_all = np.concatenate([gas["pos"], dm_pos])
    m_all = np.concatenate([gas["mass"], dm_mass])
    try:
        params = io.read_params(snapshot_path)
    except KeyError:  # no /Parameters group
        params = {}
    cosmo = Cosmology(**params["cosmology"]) if isinstance(params.get("cosmology"), dict) \
        else Cosmology()
    centre = _centre(pos_all, m_all, dm_pos, dm_mass) if centre_kpc is None \
        else np.asarray(centre_kpc, float)
    m500 = float("nan")
    if r500_kpc is None:
        r500_kpc, m500 = r500(pos_all, m_all, centre, info["redshift"], cosmo)
    lx500 = xray_luminosity(gas["pos"], gas["mass"], gas["rho"], gas["u"], centre, r500_kpc,
                            info["gamma"])
    depth = width_kpc if depth_kpc is None else depth_kpc
    maps, rows = {}, []
    los = {"xy": "z", "xz": "y", "yz": "x"}
    for axis in projections:
        img = intensity_maps(gas["pos"], gas["h"], gas["mass"], gas["rho"], gas["u"], gas["B"],
                             centre, width_kpc, pixels, axis, depth, info["gamma"])
        maps[f"I_X_{axis}"], maps[f"I_R_{axis}"] = img["I_X"], img["I_R"]
        for subset, ix_max in (("all", None), ("faint", IX_FAINT)):
            rows.append({"projection": axis, "line_of_sight": los[axis], "subset": subset,
                         **fit_power_law(img["I_X"], img["I_R"], ix_max),
                         "L_X500": lx500, "r500_kpc": float(r500_kpc)})
    T = temperature(gas["u"], info["gamma"])
    half = 0.5 * width_kpc
    meta = {
        "I_X_unit": "erg s^-1 cm^-2", "I_R_unit": "erg s^-1 cm^-2 Hz^-1",
        "jansky_per_I_R": 1e23,
        "jansky_arcsec2_per_I_R": float(1e23 * (1.0 * u.arcsec ** 2).to_value(u.sr)
                                        / (4.0 * np.pi)),
        "beam_flux_factor": beam_flux_factor(), "beam_radius_arcsec": 5.0,
        "pixels": int(pixels), "width_kpc": float(width_kpc), "depth_kpc": float(depth),
        "pixel_kpc": float(width_kpc) / pixels, "centre_kpc": [float(c) for c in centre],
        "extent_kpc": {a: [float(centre[i] - half), float(centre[i] + half),
                           float(centre[j] - half), float(centre[j] + half)]
                       for a in projections for i, j, _ in [image_axes(a)]},
        "redshift": info["redshift"], "r500_kpc": float(r500_kpc), "m500_msun": m500 * 1e10,
        "L_X500_erg_s": lx500, "nu_hz": NU_RADIO, "p": P_INDEX, "cr_fraction": CR_FRACTION,
        "gamma_min": GAMMA_MIN, "T_min_K": T_MIN, "rho_max_msun_pc3": 0.01,
        "ix_faint": IX_FAINT, "n_gas": int(len(gas["mass"])),
        "n_emitting": int(emitting(gas["rho"], T).sum()),
        **{f"peak_{k}": float(v.max()) for k, v in maps.items()},
    }
    return EmissionTables(maps, meta, pd.DataFrame(rows))
