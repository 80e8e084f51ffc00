"""Checkpoint/restart: a run killed after a snapshot and started again ends bit-identical to one
run straight through (every snapshot is a complete synchronised state): a Sedov blast, and a
cosmological TreePM run with gas, whose intervals open with the gravity of the last one's closing
evaluation (from memory when run straight, from the snapshot when resumed) and whose mesh field
does not depend on the particles' order, which the SPH sort changes, and an MHD Orszag-Tang
vortex; every interval opens with the SPH rates of the last one's closing evaluation."""
import h5py
import numpy as np
import pandas as pd
import pytest

from solver import integrate, io
from solver.io import read_params
from solver.setups import resolve

PARAMS = dict(setup="sedov", resolution=12, t_end=0.01, output_times=[0.0025, 0.005, 0.01],
              n_diagnostics=8)
# 12 across: at 8 the relative criterion's walk was the same with and without the reuse
TREEPM = dict(setup="zeldovich", resolution=12, gas=True, z_end=40.0,
              output_redshifts=[55.0, 50.0, 40.0], n_diagnostics=12)
# MHD with cleaning and PM05's switch: the opening reuses dB/dt and dpsi/dt too
MHD = dict(setup="orszag_tang", scheme="pm05_cleaned", resolution=16, t_end=0.06,
           output_times=[0.02, 0.04, 0.06], n_diagnostics=6)


WALL_CLOCK_COLUMNS = ("wall_seconds", "wall_left_seconds", "us_per_update")


class Killed(Exception):
    pass


@pytest.mark.parametrize("params", [PARAMS, TREEPM, MHD], ids=["sedov", "treepm", "mhd"])
def test_restart_is_bit_identical(tmp_path, monkeypatch, params):
    p, setup = resolve(params)
    integrate.run(p, tmp_path / "straight", setup.make_state, log=lambda *_: None)

    real_write = io.write_snapshot

    def write_then_die(path, *args, **kw):
        real_write(path, *args, **kw)
        if path.name == "snap_0001.h5":
            raise Killed

    monkeypatch.setattr(io, "write_snapshot", write_then_die)
    with pytest.raises(Killed):
        integrate.run(p, tmp_path / "resumed", setup.make_state, log=lambda *_: None)
    assert not (tmp_path / "resumed" / "final.h5").exists()
    monkeypatch.setattr(io, "write_snapshot", real_write)
    integrate.run(p, tmp_path / "resumed", setup.make_state, log=lambda *_: None)

    with h5py.File(tmp_path / "straight" / "final.h5") as a, \
            h5py.File(tmp_path / "resumed" / "final.h5") as b:
        for part in (g for g in a if g.startswith("PartType")):
            for name in a[part]:
                assert np.array_equal(a[part][name][...], b[part][name][...]), (part, name)
    da = pd.read_csv(tmp_path / "straight" / "diagnostics.csv")
    db = pd.read_csv(tmp_path / "resumed" / "diagnostics.csv")
    timed = [c for c in WALL_CLOCK_COLUMNS if c in da]
    pd.testing.assert_frame_equal(da.drop(columns=timed), db.drop(columns=timed))
    wall = db["wall_seconds"].to_numpy()
    assert np.all(np.diff(wall) >= 0)  # a resumed run's wall time counts on from the killed one's


def test_resume_refuses_other_parameters(tmp_path):
    p, setup = resolve({**PARAMS, "t_end": 0.005, "output_times": [0.0025]})
    integrate.run(p, tmp_path, setup.make_state, log=lambda *_: None)
    (tmp_path / "final.h5").unlink()
    q, _ = resolve({**PARAMS, "t_end": 0.005, "output_times": [0.0025], "courant": 0.2})
    with pytest.raises(RuntimeError, match="other parameters"):
        integrate.run(q, tmp_path, setup.make_state, log=lambda *_: None)


def test_resume_refuses_rewritten_initial_conditions(tmp_path):
    """The same ics_file path with other contents (new ICs) is another run, named in the error."""
    from solver.cosmology import Cosmology
    from solver.ics import build

    cosmo = Cosmology()
    cfg = {"box_mpc_h": 20.0, "n_parent": 8, "seed": 1, "z_start": 60.0,
           "softening_fraction": 0.05, "select_factors": [], "select_radii": [],
           "merge_radius": 1.0}
    ics = tmp_path / "ics.h5"
    build.write_ics(ics, build.parent(cfg, cosmo)[2], cosmo, 60.0, cfg)
    p, setup = resolve({"setup": "cosmological_ics", "ics_file": str(ics), "z_end": 50.0,
                        "output_redshifts": [55.0], "n_diagnostics": 2})
    run = tmp_path / "run"
    integrate.run(p, run, setup.make_state, log=lambda *_: None)
    assert len(read_params(run / "final.h5")["ics_file_sha256"]) == 64
    (run / "final.h5").unlink()
    build.write_ics(ics, build.parent({**cfg, "seed": 2}, cosmo)[2], cosmo, 60.0, cfg)
    with pytest.raises(RuntimeError, match="ics_file_sha256 differ"):
        integrate.run(p, run, setup.make_state, log=lambda *_: None)
