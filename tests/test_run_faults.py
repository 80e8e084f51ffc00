"""Long runs as users live them (issue 14): the progress line and its diagnostics columns,
non-finite states and timestep underflow stopping the run with a message instead of a traceback,
initial conditions refused before a run starts, a run killed with SIGKILL at random points that
resumes to the uninterrupted result bit for bit, and a failed snapshot write that keeps what was
written before."""
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

from solver import integrate, io
from solver.cosmology import Cosmology
from solver.integrate import RunError
from solver.setups import resolve

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEDOV = dict(setup="sedov", resolution=10, t_end=0.01, output_times=[0.0025, 0.005, 0.01],
             n_diagnostics=8)


def run_quiet(params, out, **kw):
    p, setup = resolve(params)
    return integrate.run(p, out, setup.make_state, log=kw.get("log", lambda *_: None))


def test_progress_line_and_diagnostics_columns(tmp_path, monkeypatch):
    """Every progress line has the redshift, the fraction done, the wall time, the time left,
    microseconds per update and the active fraction; diagnostics.csv carries the same figures,
    ending at 100% done."""
    monkeypatch.setattr(integrate, "PROGRESS_SECONDS", 0.0)
    lines = []
    run_quiet({"setup": "zeldovich", "resolution": 8, "gas": False, "z_end": 50.0,
               "output_redshifts": [50.0], "n_diagnostics": 4}, tmp_path, log=lines.append)
    assert len(lines) > 4
    assert "us/update" not in lines[0]  # no rates before the first step
    for line in lines[1:]:
        for part in ("z = ", "% done", "wall ", "left ~", "us/update", "active "):
            assert part in line, line
    assert "100.0% done" in lines[-1] and "z = 50" in lines[-1]
    d = pd.read_csv(tmp_path / "diagnostics.csv")
    for col in ("redshift", "fraction_done", "wall_seconds", "wall_left_seconds",
                "us_per_update", "active_fraction"):
        assert col in d, col
    assert d["fraction_done"].iloc[-1] == pytest.approx(1.0)
    assert d["redshift"].iloc[-1] == pytest.approx(50.0)
    assert (d["active_fraction"].iloc[1:] <= 1.0).all() and (d["us_per_update"].iloc[1:] > 0).all()


def test_non_finite_state_stops_the_run(tmp_path, monkeypatch):
    """A NaN velocity injected into one particle after the first snapshot: the run stops in
    that step naming the quantity, the particle's ID and position, the step and the time; the
    snapshot before it stays and no final.h5 is written."""
    real = integrate.Simulation._kick

    def poisoned(self, targets, dt_old, dt_new):
        real(self, targets, dt_old, dt_new)
        if self.state.time >= 0.0025 and len(targets):
            self.state.vel[targets[0], 1] = np.nan

    monkeypatch.setattr(integrate.Simulation, "_kick", poisoned)
    with pytest.raises(RunError) as err:
        run_quiet(SEDOV, tmp_path)
    msg = str(err.value)
    for part in ("non-finite vel", "particle ID", "at position", "in step", "t = 0.00"):
        assert part in msg, msg
    assert (tmp_path / "snapshots" / "snap_0000.h5").exists()
    assert not (tmp_path / "final.h5").exists()


def cli(params, out, tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(params))
    return subprocess.run([sys.executable, "-m", "solver", "run", str(path), "--out", str(out),
                           "--threads", "1"], capture_output=True, text=True, cwd=ROOT)


def test_timestep_underflow_is_a_message(tmp_path):
    """The user's trap: a shock tube with the viscosity off (a 1e5 pressure jump: the particles
    interpenetrate and two meet, at step ~6000). The error names the particles that set the
    step and the criterion, with no Python traceback, and exit code 1."""
    res = cli({"setup": "shocktube", "resolution": 200, "alpha_av_min": 0.0,
               "alpha_av_max": 0.0, "conductivity": False, "t_end": 0.1,
               "left": {"rho": 1.0, "P": 1000.0}, "right": {"rho": 1.0, "P": 0.01}},
              tmp_path / "run", tmp_path)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    assert "timestep underflow" in res.stderr and "particle ID" in res.stderr
    assert any(c in res.stderr for c in ("Courant step", "force step", "limiter")), res.stderr


@pytest.mark.parametrize("dataset, value", [("Coordinates", np.nan), ("Masses", 0.0)])
def test_bad_initial_conditions_are_refused(tmp_path, dataset, value):
    """Particle ICs with a NaN coordinate or a zero mass: refused before the run starts,
    naming the dataset; nothing is written."""
    p, setup = resolve({"setup": "plummer", "resolution": 6})
    st = setup.make_state(p)
    ics = tmp_path / "ics.h5"
    io.write_snapshot(ics, st, {"setup": "plummer"}, header=Cosmology().snapshot_attrs(60.0))
    with h5py.File(ics, "r+") as f:
        f[f"PartType1/{dataset}"][3] = value
    res = cli({"setup": "cosmological_ics", "ics_file": str(ics), "z_end": 59.0,
               "output_redshifts": [59.0]}, tmp_path / "run", tmp_path)
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
    assert f"PartType1/{dataset}" in res.stderr
    assert not list((tmp_path / "run").glob("snapshots/*.h5"))


def test_sigkill_at_random_points_resumes_bit_for_bit(tmp_path):
    """The run is killed with SIGKILL at 5 random points (seeded; the seed and the points are
    printed): each time once it has written a diagnostics row more than it resumed from, plus a
    random 0-0.5 s. It resumes from its work folder each time (a checkpoint every interval), and
    its final snapshot equals the uninterrupted run's, dataset for dataset, bit for bit."""
    params = {**SEDOV, "resolution": 12, "t_end": 0.03, "output_times": [0.03],
              "n_diagnostics": 120, "checkpoint_seconds": 0.0}
    assert cli(params, tmp_path / "straight", tmp_path).returncode == 0
    seed = int(time.time()) % 100000
    rng = np.random.default_rng(seed)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(params))
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "solver", "run", str(path), "--out", str(out), "--threads", "1"]

    def rows():
        try:
            return len((out / "diagnostics.csv").read_text().splitlines())
        except FileNotFoundError:
            return 0

    points = []
    for _ in range(5):
        start = rows()
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        while rows() <= start and proc.poll() is None:
            time.sleep(0.02)
        time.sleep(rng.uniform(0.0, 0.5))
        assert proc.poll() is None, "the run ended before it was killed: make it longer"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        points.append(rows())
    print(f"SIGKILL seed {seed}: killed with {points} diagnostics rows written")
    assert subprocess.run(cmd, cwd=ROOT, capture_output=True).returncode == 0
    with h5py.File(tmp_path / "straight" / "final.h5") as a, h5py.File(out / "final.h5") as b:
        assert a["Header"].attrs["Time"] == b["Header"].attrs["Time"]
        for name in a["PartType0"]:
            assert np.array_equal(a["PartType0"][name][...], b["PartType0"][name][...]), name


def test_failed_snapshot_write_keeps_the_previous_files(tmp_path, monkeypatch):
    """A full disk while the second snapshot is written (an OSError injected into the HDF5
    writer): the error names the file, the first snapshot and the diagnostics stay readable,
    no temporary file is left and no final.h5 is written."""
    real = h5py.Group.create_dataset

    def full_disk(self, name, *args, **kw):
        if "snap_0002" in self.file.filename:
            raise OSError(28, "No space left on device")
        return real(self, name, *args, **kw)

    monkeypatch.setattr(h5py.Group, "create_dataset", full_disk)
    with pytest.raises(OSError) as err:
        run_quiet(SEDOV, tmp_path)
    assert "snap_0002.h5" in str(err.value) and "No space left" in str(err.value)
    state, _ = io.read_snapshot(tmp_path / "snapshots" / "snap_0001.h5")
    assert state.time == pytest.approx(0.005)
    assert pd.read_csv(tmp_path / "diagnostics.csv")["time"].max() >= 0.005
    assert not list(tmp_path.rglob(".*.tmp*"))
    assert not (tmp_path / "final.h5").exists()
