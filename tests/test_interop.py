"""The snapshots and GRAFIC folders open in the community's tools (the ``interop`` extra):
yt's GadgetHDF5 frontend and pynbody's GadgetHDF and GrafIC readers read the values h5py reads,
in the same physical units (contracts.md, "Snapshots"; the /Units group gives the cgs factors).

What the tools need (the recipes to document in the README):

* yt never reads /Units and, when the header has OmegaLambda != 0, takes lengths as comoving
  kpc/h, masses as 1e10 Msun/h and velocities as sqrt(a) km/s; its origin is 0, not BoxLo. So
  ``unit_base`` must name *physical* units (("value", "cm") tuples, not the UnitLength_in_cm
  keys, which yt takes as comoving/h) and ``bounding_box`` the box (``yt_load`` below). It has no
  unit for MagneticField (dimensionless): ``ds.arr(B.d, "code_magnetic")`` gives gauss.
* pynbody takes the units from /Units, the redshift from the header, the cosmology (h,
  Omega0, ...) only from /Parameters (a cosmological snapshot copies it there, with the
  datasets' aexp- and h-scale-exponents 0: physical, no h), and computes the age from it; an
  idealised run's age must be set from the header's Time (``pynbody_load`` below).
  MagneticField has no units: times UnitMagneticField_in_gauss it is in gauss.
* GRAFIC levels: ``pynbody.load(folder)``, one particle a cell at the Zel'dovich position of
  its ic_velc* velocity (pynbody's growth rate), positions in comoving Mpc ("Mpc a").
"""
import h5py
import numpy as np
import pytest
from astropy import units as u

yt = pytest.importorskip("yt")
pynbody = pytest.importorskip("pynbody")

from solver import io  # noqa: E402
from solver.cosmology import Cosmology  # noqa: E402
from solver.ics import build, cluster, grafic  # noqa: E402
from solver.integrate import run  # noqa: E402
from solver.setups import resolve  # noqa: E402

pytestmark = [pytest.mark.usefixtures("serial"),
              # pynbody warns of the defaults it assumes (a, h of idealised runs) and of arrays
              # without unit attributes (MagneticField, ...)
              pytest.mark.filterwarnings("ignore::RuntimeWarning:pynbody"),
              pytest.mark.filterwarnings("ignore::UserWarning:pynbody")]

F64 = 1e-12  # float64 values through the tools' unit conversions
COSMO = Cosmology()
Z = 60.0
# ---------------------------------------------------------------------------------------------
# the loaders the README documents


def yt_load(path):
    """yt with the snapshot's own (physical) units and box."""
    return yt.load(str(path), **io.yt_load_kwargs(path))


def pynbody_load(path):
    """pynbody, with the age of an idealised run (pynbody would give its default cosmology's
    age today; a cosmological snapshot's /Parameters give it the cosmology, so the age)."""
    s = pynbody.load(str(path))
    with h5py.File(path, "r") as f:
        if "HubbleParam" not in f["Header"].attrs:
            s.properties["time"] = float(f["Header"].attrs["Time"]
                                         * f["Units"].attrs["UnitTime_in_s"]) * pynbody.units.s
    return s


# ---------------------------------------------------------------------------------------------
# the reference: h5py and the /Units factors, as astropy quantities in cgs


def reference(path):
    with h5py.File(path, "r") as f:
        un = {k: float(v) for k, v in f["Units"].attrs.items()}
        hdr = dict(f["Header"].attrs)
        L, M, V = (un["UnitLength_in_cm"] * u.cm, un["UnitMass_in_g"] * u.g,
                   un["UnitVelocity_in_cm_per_s"] * u.cm / u.s)
        scale = {"Coordinates": L, "Velocities": V, "Masses": M, "Density": M / L ** 3,
                 "InternalEnergy": V ** 2, "SmoothingLength": L,
                 "MagneticField": un["UnitMagneticField_in_gauss"] * u.G}
        parts = {}
        for group in ("PartType0", "PartType1"):
            if group in f:
                g = f[group]
                # (astropy's gauss has no cgs decomposition: it is kept in G)
                parts[group] = {k: g[k][...] * scale[k] if k == "MagneticField"
                                else (g[k][...] * scale[k]).cgs for k in scale if k in g}
                parts[group]["ParticleIDs"] = g["ParticleIDs"][...]
    time = (hdr["Time"] * un["UnitTime_in_s"] * u.s).to(u.Gyr)
    return hdr, time, parts


def close(tool, ref, rtol=F64):
    """Tool values (already in ref's cgs unit) against ref, to rtol of the largest |ref|."""
    ref = np.asarray(ref.value)
    np.testing.assert_allclose(np.asarray(tool), ref, rtol=rtol,
                               atol=rtol * max(np.abs(ref).max(), 1e-300))


YT_FIELDS = {"Coordinates": "cm", "Velocities": "cm/s", "Masses": "g",
             "Density": "g/cm**3", "InternalEnergy": "cm**2/s**2", "SmoothingLength": "cm"}
PYNBODY_FIELDS = {"Coordinates": ("pos", "cm"), "Velocities": ("vel", "cm s**-1"),
                  "Masses": ("mass", "g"), "Density": ("rho", "g cm**-3"),
                  "InternalEnergy": ("u", "cm**2 s**-2"), "SmoothingLength": ("smooth", "cm")}


def check_yt(ds, parts):
    ad = ds.all_data()
    for group, ref in parts.items():
        order = np.argsort(ad[group, "ParticleIDs"].d)
        np.testing.assert_array_equal(ad[group, "ParticleIDs"].d[order].astype(np.int64),
                                      np.sort(ref["ParticleIDs"]))
        ref_order = np.argsort(ref["ParticleIDs"])
        for name, unit in YT_FIELDS.items():
            if name in ref:
                close(ad[group, name].to(unit).d[order], ref[name][ref_order])
        if "MagneticField" in ref:
            # yt's Gadget frontend gives MagneticField no unit: it is in code_magnetic
            b = ds.arr(ad[group, "MagneticField"].d, "code_magnetic").to("gauss")
            close(b.d[order], ref["MagneticField"][ref_order])
    # the SPH gas density field is the particles' own
    close(np.sort(ad["gas", "density"].to("g/cm**3").d),
          np.sort(parts["PartType0"]["Density"]))


def check_pynbody(s, parts):
    for group, fam in (("PartType0", s.gas), ("PartType1", s.dm)):
        if group not in parts:
            assert len(fam) == 0
            continue
        ref = parts[group]
        np.testing.assert_array_equal(np.asarray(fam["iord"]), ref["ParticleIDs"])
        for name, (key, unit) in PYNBODY_FIELDS.items():
            if name in ref:
                close(fam[key].in_units(unit), ref[name])
        if "MagneticField" in ref:
            b = fam["MagneticField"]
            assert isinstance(b.units, pynbody.units.NoUnit)
            with h5py.File(s.filename, "r") as f:
                factor = f["Units"].attrs["UnitMagneticField_in_gauss"]
            close(np.asarray(b) * factor, ref["MagneticField"])


# ---------------------------------------------------------------------------------------------
# the snapshots


@pytest.fixture(scope="module")
def idealised(tmp_path_factory):
    """A 3D MHD snapshot in code units: a fast wave along (1, 1, 0) on an 8^3 lattice."""
    p, setup = resolve(dict(setup="mhd_wave", dimension=3, resolution=8, direction="diagonal",
                            amplitude=0.01, t_end=0.01, output_times=[0.01]))
    out = tmp_path_factory.mktemp("wave")
    run(p, out, setup.make_state, log=lambda *_: None)
    return out / "final.h5"


@pytest.fixture(scope="module")
def zoom_ics(tmp_path_factory, small_zoom):
    """Zoom ICs at z = 60 (gas with B and three levels of dark matter) and their GRAFIC levels."""
    CFG, masks = small_zoom
    out = tmp_path_factory.mktemp("zoom")
    real, _, state = build.zoom_ics(CFG, masks, [2, 4], COSMO)
    build.write_ics(out / "particles.h5", state, COSMO, Z, CFG)
    cluster.write_grafic(out / "grafic", real, masks, COSMO, Z)
    return out, real, state


def test_yt_reads_an_idealised_snapshot(idealised):
    hdr, time, parts = reference(idealised)
    assert np.ptp(parts["PartType0"]["MagneticField"].value, axis=0).min() > 0
    ds = yt_load(idealised)
    assert not ds.cosmological_simulation
    assert float(ds.current_time.to("s")) == pytest.approx(time.to_value(u.s), rel=F64)
    np.testing.assert_allclose(ds.domain_left_edge.to("cm").d, hdr["BoxLo"], rtol=F64)
    np.testing.assert_allclose(ds.domain_width.to("cm").d, hdr["BoxLengths"], rtol=F64)
    check_yt(ds, parts)


def test_pynbody_reads_an_idealised_snapshot(idealised):
    _, time, parts = reference(idealised)
    s = pynbody_load(idealised)
    assert len(s) == len(s.gas) == len(parts["PartType0"]["ParticleIDs"])
    assert float(s.properties["time"].in_units("Gyr")) == pytest.approx(time.to_value(u.Gyr),
                                                                         rel=F64)
    check_pynbody(s, parts)


def test_yt_reads_a_cosmological_snapshot_in_physical_units(zoom_ics):
    out, _, state = zoom_ics
    path = out / "particles.h5"
    hdr, time, parts = reference(path)
    assert len(parts["PartType1"]["Masses"]) == state.n - state.n_gas > 0
    assert parts["PartType0"]["MagneticField"][:, 0].min() > 0 * u.G
    ds = yt_load(path)
    assert ds.cosmological_simulation
    assert ds.current_redshift == pytest.approx(Z, rel=F64)
    assert ds.hubble_constant == pytest.approx(COSMO.h, rel=F64)
    assert ds.omega_matter == pytest.approx(COSMO.omega_m, rel=F64)
    # yt computes the age from its cosmology (Time is not read); measured 2e-7
    assert float(ds.current_time.to("Gyr")) == pytest.approx(time.to_value(u.Gyr), rel=1e-5)
    check_yt(ds, parts)


def test_pynbody_reads_a_cosmological_snapshot_in_physical_units(zoom_ics):
    out, _, state = zoom_ics
    path = out / "particles.h5"
    hdr, time, parts = reference(path)
    s = pynbody_load(path)
    assert (len(s.gas), len(s.dm)) == (state.n_gas, state.n - state.n_gas)
    assert s.properties["a"] == pytest.approx(1 / (1 + Z), rel=F64)
    assert s.properties["z"] == pytest.approx(Z, rel=F64)
    for key, value in (("h", COSMO.h), ("omegaM0", COSMO.omega_m),
                       ("omegaL0", COSMO.omega_lambda), ("omegaB0", COSMO.omega_b)):
        assert s.properties[key] == pytest.approx(value, rel=F64), key
    # pos, vel, mass carry no factors of a or h (the datasets' aexp- and h-scale-exponents are
    # 0): plain cgs multiples
    for key in ("pos", "vel", "mass"):
        assert not {"a", "h"} & set(str(s[key].units).replace("**", " ").split()), s[key].units
    check_pynbody(s, parts)
    # the age with the header's cosmology (matter + Lambda, as the solver's): measured 1e-15
    assert float(s.properties["time"].in_units("Gyr")) == pytest.approx(time.to_value(u.Gyr),
                                                                         rel=1e-9)


def test_pynbody_reads_the_grafic_levels(zoom_ics):
    out, real, state = zoom_ics
    m_parent = state.mass[state.n_gas:].max() * 1e10  # Msun: a parent cell's mass
    for level, g in enumerate(real.grids):
        folder = out / "grafic" / f"level_{level:03d}"
        hdr, fields = grafic.read_level(folder)
        n = (hdr["n1"], hdr["n2"], hdr["n3"])
        assert n == g.shape and len(set(n)) == 1  # pynbody's reader needs cubic grids
        s = pynbody.load(str(folder))
        assert len(s) == len(s.dm) == np.prod(n)  # one particle a cell
        assert s.properties["a"] == pytest.approx(1 / (1 + Z), rel=1e-6)
        assert s.properties["h"] == pytest.approx(COSMO.h, rel=1e-6)
        # particle order: x fastest, then y, then z (the slabs' order)
        flat = {k: v.ravel(order="F") for k, v in fields.items()}
        vel = s["vel"].in_units("km s**-1")
        for i, axis in enumerate("xyz"):
            np.testing.assert_array_equal(np.asarray(vel[:, i]), flat[f"ic_velc{axis}"])
        np.testing.assert_array_equal(np.asarray(s["deltab"]), flat["ic_deltab"])
        np.testing.assert_array_equal(np.asarray(s["refmap"]), flat["ic_refmap"])
        # pynbody places each particle at its cell centre (comoving Mpc) plus the Zel'dovich
        # offset of its velocity
        idx = np.indices(n).reshape(3, -1, order="F").T
        centre = np.array([hdr["x1o"], hdr["x2o"], hdr["x3o"]]) + (idx + 0.5) * hdr["dx"]
        offset = s["zeldovich_offset"].in_units("Mpc a")
        pos = s["pos"].in_units("Mpc a")
        np.testing.assert_allclose(np.asarray(pos - offset), centre, rtol=0,
                                   atol=1e-6 * hdr["dx"] * n[0])
        # ... which is the realisation's displacement (comoving Mpc/h / h) to the difference of
        # pynbody's growth rate from the solver's at float32 Omegas: measured 1.05e-4
        psi = np.stack([real.fields[level][k].ravel(order="F") for k in (1, 2, 3)], 1) / COSMO.h
        np.testing.assert_allclose(np.asarray(offset), psi, rtol=0, atol=3e-4 * np.abs(psi).max())
        # the mass of a cell is the snapshot's (parent mass / factor^3; pynbody's mean matter
        # density from the float32 header and its Msol: measured 5e-6)
        np.testing.assert_allclose(np.asarray(s["mass"].in_units("Msol")),
                                   m_parent / g.factor ** 3, rtol=2e-5)
        # the physical positions at a
        close(s["pos"].in_units("cm"), (np.asarray(pos) * s.properties["a"] * u.Mpc).cgs)
