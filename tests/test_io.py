"""Snapshots follow ../shared/design/contracts.md and are written atomically."""
import h5py
import numpy as np
import pytest

from solver import io
from solver.setups import resolve


def test_snapshot_layout(tmp_path):
    p, setup = resolve({"setup": "sedov", "resolution": 8})
    st = setup.make_state(p)
    io.write_snapshot(tmp_path / "s.h5", st, p)
    with h5py.File(tmp_path / "s.h5") as f:
        hdr = f["Header"].attrs
        for key in ("Time", "BoxSize", "Dimension", "NumPart_ThisFile", "NumPart_Total",
                    "NumPart_Total_HighWord", "MassTable", "NumFilesPerSnapshot",
                    "Flag_DoublePrecision", "Periodic"):
            assert key in hdr, key
        assert list(hdr["NumPart_Total"]) == [512, 0, 0, 0, 0, 0]
        assert hdr["Flag_DoublePrecision"] == 1 and hdr["Dimension"] == 3
        for key in ("UnitLength_in_cm", "UnitMass_in_g", "UnitVelocity_in_cm_per_s",
                    "UnitTime_in_s", "UnitMagneticField_in_gauss"):
            assert key in f["Units"].attrs
        un = f["Units"].attrs
        # B in gauss: B_G^2 / 8 pi is the code's magnetic pressure B^2 / 2 in cgs
        assert un["UnitMagneticField_in_gauss"] ** 2 / (8 * np.pi) == pytest.approx(
            0.5 * un["UnitMass_in_g"] / (un["UnitLength_in_cm"] * un["UnitTime_in_s"] ** 2))
        par = f["Parameters"].attrs
        assert par["setup"] == "sedov" and "git_commit" in par and "code_version" in par
        gas = f["PartType0"]
        for key in ("Coordinates", "Velocities", "Masses", "ParticleIDs", "SmoothingLength",
                    "Density", "InternalEnergy", "AlphaAV"):
            assert key in gas
        assert gas["Coordinates"].shape == (512, 3) and gas["Coordinates"].dtype == np.float64
    back, params = io.read_snapshot(tmp_path / "s.h5")
    assert params["output_times"] == p["output_times"]
    for name in ("pos", "vel", "u", "h", "mass", "ids"):
        assert np.array_equal(back.arrays[name], st.arrays[name])


def test_run_snapshots_hold_the_rates_a_resume_reuses(tmp_path):
    """A run's snapshot holds the SPH rates (and the MHD ones with a field) and reads them back;
    one without them (older, or initial conditions) says so, and a resume evaluates afresh."""
    p, setup = resolve({"setup": "orszag_tang", "scheme": "pm05_cleaned", "resolution": 8})
    st = setup.make_state(p)
    for i, key in enumerate(("acc_hydro", "dudt", "omega", "divv", "vsig", "lap_u", "dBdt",
                             "dpsidt")):
        st.arrays[key][...] = np.random.default_rng(i).random(st.arrays[key].shape)
    io.write_snapshot(tmp_path / "s.h5", st, p)
    assert io.holds_sph_rates(tmp_path / "s.h5")
    back, _ = io.read_snapshot(tmp_path / "s.h5")
    for key in ("acc_hydro", "dudt", "omega", "divv", "vsig", "lap_u", "dBdt", "dpsidt"):
        assert np.array_equal(back.arrays[key], st.arrays[key]), key
    with h5py.File(tmp_path / "s.h5", "a") as f:
        del f["PartType0/PsiRate"]
    assert not io.holds_sph_rates(tmp_path / "s.h5")
    ics = {k: v for k, v in p.items() if k != "scheme"}  # initial conditions: no rates
    io.write_snapshot(tmp_path / "ics.h5", st, ics)
    assert not io.holds_sph_rates(tmp_path / "ics.h5")


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "x.h5"
    with pytest.raises(RuntimeError):
        with io.atomic_path(target) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("killed")
    assert list(tmp_path.iterdir()) == []
