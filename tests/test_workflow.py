"""The Snakemake workflow: the ci scale end to end, dry run and lint, and config validation.

Each test runs snakemake in a temporary copy of Snakefile, config/, workflow/ and resources/ (the
reference solutions), so the repo's results/ and .snakemake/ are never touched."""
import contextlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

from solver.analysis.mhd_tests import read_maps
from solver.ics import grafic

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
CI_SWEEP = [0.2, 1.0, 5.0]
FIGURES = ["validation_sod", "validation_sedov", "validation_gravity", "fig01_orszag_tang",
           "fig02_orszag_tang_divb", "fig03_blast", "fig04_blast_divb", "figA1_shocktube_1b",
           "fig05_cluster_maps", "fig06_cluster_maps_cleaned", "fig07_cluster_profiles",
           "fig08_cluster_history", "fig09_cluster_maps_high", "fig10_resistivity_profiles",
           "fig11_emission"]
CLUSTER_SCHEMES = ["standard", "control", "constant", "cleaned", "pm05_cleaned", "tp13_cleaned"]
MHD_SCHEMES = ["standard", "pm05_cleaned", "tp13_cleaned"]
TABLES = ["idealized/sod/hydro/sod_profile.csv", "idealized/sod/hydro/dim~3/sod_profile.csv",
          "idealized/sod/hydro/sod_l1.csv", "idealized/sedov/hydro/sedov_profile.csv",
          "idealized/sedov/hydro/sedov_radius.csv", "idealized/sedov/hydro/sedov_energy.csv",
          "idealized/shocktube_1b/shocktube_1b_l1.csv", "idealized/evrard/hydro/evrard_energy.csv",
          "idealized/zeldovich/hydro/zeldovich_growth.csv"] + [
          f"idealized/shocktube_1b/{s}/shocktube_1b_profile.csv" for s in MHD_SCHEMES]
# (setup, time of the figure, mean density): the maps of Figs 1-4
MAPS = {"orszag_tang": ("1.0", 25.0 / (36.0 * np.pi)), "blast": ("0.03", 1.0)}


def workflow_copy(dest):
    for name in ("Snakefile", "config", "workflow", "resources"):
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dest / name)
        else:
            shutil.copy(src, dest / name)
    return dest


def snakemake(workdir, *args):
    return subprocess.run(SNAKEMAKE + list(args), cwd=workdir, capture_output=True, text=True)


@pytest.fixture(scope="module")
def ci(tmp_path_factory):
    """results/ci of a complete `snakemake --cores 2 --config scale=ci` in a fresh copy, with the
    sigma sweep at the ends of the paper's range and the default only (the CI budget: each
    value is a cluster run, about 2 minutes at ci)."""
    work = workflow_copy(tmp_path_factory.mktemp("ci"))
    run = snakemake(work, "--cores", "2", "--config", "scale=ci", f"sweep={{sigma: {CI_SWEEP}}}")
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-5000:]
    (work / "results" / "ci" / "snakemake.out").write_text(run.stdout + run.stderr)
    return work / "results" / "ci"


def test_the_dag_ends_with_a_summary(ci):
    """The last lines of the DAG say where the figures and the report are and which jobs took
    longest (from their benchmark files)."""
    out = (ci / "snakemake.out").read_text()
    assert "figures (PDF and PNG) in results/ci/figures/" in out
    assert "snakemake --report report.html" in out
    assert "Longest jobs (wall time): " in out and "cosmo/" in out


def test_dag_report_accounts_for_every_job(ci):
    """benchmarks/dag_report.py reads the ci run's log: every job the run counted, all finished,
    every simulation's benchmark in its table, and the span no longer than the jobs' walls."""
    work = ci.parents[1]
    log = sorted((work / ".snakemake/log").glob("*.snakemake.log"))[0]  # the fixture's run
    out = subprocess.run([sys.executable, str(REPO / "benchmarks/dag_report.py"), "--workdir",
                          str(work), "--scale", "ci", "--log", str(log)],
                         capture_output=True, text=True, check=True).stdout
    total = re.findall(r"^(\d+) of (\d+) steps", (ci / "snakemake.out").read_text(), re.M)[-1][1]
    stages, rest = out.split("\nDAG wall time")
    span, jobs = re.search(r"\*\*([\d.]+) min .*\*\*; (\d+) jobs$", rest, re.M).groups()
    assert jobs == total
    walls = [float(row.split("|")[3]) for row in stages.splitlines()[2:]]  # minutes
    assert 0 < float(span) <= sum(walls) + 0.05 * len(walls)  # each rounded to 0.1 min
    for bench in ci.glob("**/benchmark.tsv"):
        assert f"| {bench.parent.relative_to(ci.parent)} |" in out


def test_dag_report_counts_a_run_resumed_across_logs(tmp_path):
    """A DAG killed while two runs work side by side, and started again: each log's span
    reaches to where its killed runs had checkpointed (the runs' own clocks beyond their last
    attempts' benchmarks: 1000 s and 800 s from 10:00, past the log's last finished job at
    10:10), the longer one only, as they ran at the same time; the second log adds its 5
    minutes. Each run's rate is its clock over all its updates."""
    runs = {"standard": 1000.0, "cleaned": 800.0}  # compute checkpointed before the kill, s

    def job(scheme):
        return (f"    benchmark: results/laptop/idealized/orszag_tang/{scheme}/benchmark.tsv\n"
                f"    wildcards: scale=laptop, setup=orszag_tang, scheme={scheme}, variant=\n"
                "    threads: 1\n")
    logs = tmp_path / ".snakemake/log"
    logs.mkdir(parents=True)
    (logs / "1.snakemake.log").write_text(
        "[Mon Dec 21 10:00:00 2026]\nlocalrule sod_l1:\n    jobid: 1\n"
        + "".join(f"[Mon Dec 21 10:00:00 2026]\nlocalrule run_idealized:\n    jobid: {k}\n"
                  + job(scheme) for k, scheme in enumerate(runs, 2))
        + "[Mon Dec 21 10:10:00 2026]\nFinished jobid: 1 (Rule: sod_l1)\n")  # then killed
    (logs / "2.snakemake.log").write_text(
        "".join(f"[Mon Dec 21 12:00:00 2026]\nlocalrule run_idealized:\n    jobid: {k}\n"
                + job(scheme) for k, scheme in enumerate(runs, 5))
        + "[Mon Dec 21 12:05:00 2026]\nFinished jobid: 5 (Rule: run_idealized)\n"
        + "[Mon Dec 21 12:05:00 2026]\nFinished jobid: 6 (Rule: run_idealized)\n")
    for scheme, before in runs.items():
        run = tmp_path / "results/laptop/idealized/orszag_tang" / scheme
        run.mkdir(parents=True)
        (run / "benchmark.tsv").write_text("s\tcpu_time\n295.0\t290.0\n")
        pd.DataFrame({"wall_seconds": [0.0, before, before + 295.0],
                      "n_updates": [0, 1e6, 2e6]}).to_csv(run / "diagnostics.csv", index=False)
    (tmp_path / "workflow/rules").mkdir(parents=True)
    out = subprocess.run([sys.executable, str(REPO / "benchmarks/dag_report.py"), "--workdir",
                          str(tmp_path), "--log", *sorted(map(str, logs.iterdir()))],
                         capture_output=True, text=True, check=True).stdout
    assert "**21.7 min (0.36 h)**; 3 jobs, 2 killed and rerun\n" in out  # 1000 s + 300 s
    assert "| idealised runs: orszag_tang | 2 | 10.0 | 10.0 | 9.7 |" in out  # CPU once
    assert "| laptop/idealized/orszag_tang/standard | 1 | 295 | 290 | 2e+06 | 647.5 |" in out
    assert "| laptop/idealized/orszag_tang/cleaned | 1 | 295 | 290 | 2e+06 | 547.5 |" in out


def test_every_figure_and_table_exists(ci):
    for name in FIGURES:
        for ext in ("pdf", "png"):
            assert (ci / "figures" / f"{name}.{ext}").stat().st_size > 1000
    for table in TABLES:
        df = pd.read_csv(ci / table)
        assert len(df) > 0, table
        assert np.isfinite(df.select_dtypes("number").to_numpy(float)).all(), table
    for setup, (time, _) in MAPS.items():
        for scheme in MHD_SCHEMES:
            assert (ci / f"idealized/{setup}/{scheme}/maps_t{time}.h5").stat().st_size > 1000


@pytest.mark.parametrize("setup", sorted(MAPS))
def test_mhd_maps_hold_sane_numbers(ci, setup):
    """The rendered density integrates to the mass (its mean is the mean density), B^2/2 to the
    magnetic energy of the diagnostics, alpha_B lies in [0, 1], eps_B is finite where B is."""
    time, rho_mean = MAPS[setup]
    for scheme in MHD_SCHEMES:
        run = ci / f"idealized/{setup}/{scheme}"
        maps, attrs = read_maps(run / f"maps_t{time}.h5")
        assert attrs["scheme"] == scheme and attrs["time"] == pytest.approx(float(time))
        assert maps["rho"].mean() == pytest.approx(rho_mean, rel=0.01), (scheme, maps["rho"].mean())
        diag = pd.read_csv(run / "diagnostics.csv")
        emag = diag.loc[np.isclose(diag["time"], float(time)), "magnetic_energy"].iloc[0]
        assert maps["pmag"].mean() * attrs["box_area"] == pytest.approx(emag, rel=0.02)
        assert np.nanmin(maps["alpha_B"]) >= 0.0 and np.nanmax(maps["alpha_B"]) <= 1.0 + 1e-9
        assert np.isfinite(maps["pmag"]).all() and np.nanmax(maps["divb_error"]) < 1.0
        assert maps["rho"].shape == (maps["y"].size, maps["x"].size)


def test_orszag_tang_cleaning_lowers_the_divergence_error(ci):
    err = {s: read_maps(ci / f"idealized/orszag_tang/{s}/maps_t1.0.h5")[1]["mean_log_divb_error"]
           for s in MHD_SCHEMES}
    assert err["pm05_cleaned"] < err["standard"] - 0.3 and err["tp13_cleaned"] < err["standard"]


def test_shocktube_1b_l1(ci):
    l1 = pd.read_csv(ci / "idealized/shocktube_1b/shocktube_1b_l1.csv")
    assert list(l1["scheme"]) == MHD_SCHEMES
    for q in ("l1_rho", "l1_vx", "l1_By"):
        assert (l1[q] > 0).all() and (l1[q] < 0.3).all(), (q, list(l1[q]))
    prof = pd.read_csv(ci / "idealized/shocktube_1b/tp13_cleaned/shocktube_1b_profile.csv")
    assert prof["time"].eq(0.03).all() and prof["x"].between(-0.5, 0.5).all()
    assert prof["By"].between(0.3, 3.2).all() and prof["By_ref"].between(0.48, 2.88).all()


def test_sod_l1_falls_with_resolution(ci):
    l1 = pd.read_csv(ci / "idealized/sod/hydro/sod_l1.csv")
    one = l1[l1["dimension"] == 1].sort_values("resolution")
    assert len(one) >= 3 and (l1["dimension"] == 3).sum() == 1
    for q in ("l1_rho", "l1_vx", "l1_P"):
        assert (np.diff(one[q]) < 0).all(), f"{q} does not fall with resolution: {list(one[q])}"
        assert (l1[q] > 0).all() and (l1[q] < 0.2).all(), q


def test_sod_profile_in_range(ci):
    prof = pd.read_csv(ci / "idealized/sod/hydro/sod_profile.csv")
    assert prof["rho"].between(0.1, 1.2).all() and prof["P"].between(0.05, 1.2).all()
    assert prof["vx"].between(-0.2, 1.2).all() and prof["time"].eq(0.2).all()


def test_sedov_shock_radius_and_energy(ci):
    rad = pd.read_csv(ci / "idealized/sedov/hydro/sedov_radius.csv")
    assert len(rad) >= 3 and (np.diff(rad["r_shock"]) > 0).all()
    assert abs(rad["rel_error"].iloc[-1]) < 0.05, rad
    energy = pd.read_csv(ci / "idealized/sedov/hydro/sedov_energy.csv")
    assert energy["rel_error"].iloc[0] == 0.0
    assert energy["rel_error"].abs().max() < 0.05, energy["rel_error"].abs().max()


@pytest.fixture(scope="module")
def copy(tmp_path_factory):
    return workflow_copy(tmp_path_factory.mktemp("dry"))


def test_gravity_validations(ci):
    """ci scale: Evrard at 12 cells across keeps its total energy to 1%
    (measured 0.14%); the Zel'dovich wave at 16 across (8 particles a wavelength) follows
    linear growth to 3% (measured 1.2%; tests/test_cosmological.py has the physics at 24)."""
    ev = pd.read_csv(ci / "idealized/evrard/hydro/evrard_energy.csv")
    assert ev["total_rel_change"].abs().max() < 0.01
    zd = pd.read_csv(ci / "idealized/zeldovich/hydro/zeldovich_growth.csv")
    assert len(zd) == 8 and zd["rel_error"].abs().max() < 0.03


def test_zoom_chain(ci):
    """Selection run -> candidates -> each candidate's DM-only zoom until one qualifies ->
    halo.json and masks -> both resolutions' zoom ICs (particles and GRAFIC levels, one a
    power of 2: zoom.dyadic) -> the chosen zoom's contamination table."""
    cfg = yaml.safe_load((REPO / "config/scales/ci.yaml").read_text())["zoom"]["ics"]
    halo = json.loads((ci / "ics/halo.json").read_text())
    assert 1 / 3 < halo["m200_msun"] / cfg["target_m200_msun"] < 3
    # the chosen is the first candidate that qualifies, and every earlier one is recorded
    tried = halo["tried"]
    assert tried[-1]["qualifies"] and not any(t["qualifies"] for t in tried[:-1])
    assert halo["candidate"] == len(tried) - 1
    assert abs(halo["zoom_m200_msun"] / cfg["target_m200_msun"] - 1) <= cfg["m200_tolerance"]
    assert tried[-1]["n_low_res"] == 0
    n_gas = {}
    for res in ("standard", "high"):
        with h5py.File(ci / f"ics/{res}/particles.h5") as f:
            n_gas[res] = f["Header"].attrs["NumPart_Total"][0]
            assert f["Header"].attrs["Redshift"] == cfg["z_start"]
            assert np.all(f["PartType0/MagneticField"][:, 0] > 0)
        for level in range(1 + int(np.log2(cfg["factors"][res][-1]))):
            hdr, fields = grafic.read_level(ci / f"ics/{res}/grafic/level_{level:03d}")
            assert hdr["n1"] == hdr["n2"] == hdr["n3"] and np.isfinite(fields["ic_velcx"]).all()
    # the gas: one particle a cell of the finest level, on the innermost mask refined there
    with np.load(ci / "ics/masks.npz") as f:
        cells = [f[f"arr_{i}"].sum() for i in range(len(f.files))]
    for res in ("standard", "high"):
        factors = cfg["factors"][res]
        inner = factors.index(factors[-1])  # the first radius refined to the finest factor
        assert n_gas[res] == cells[inner] * factors[-1] ** 3 > 0
    cont = pd.read_csv(ci / "ics/standard/contamination.csv")
    assert cont["low_res_mass_fraction"].between(0, 1).all() and (cont["m200_msun"] > 0).all()
    inside = cont[cont["radius_r200"] <= cfg["clean_r200"]]
    assert (inside["n_low_res"] == 0).all()


def test_cluster_tables(ci):
    """Every cluster run's tables exist and hold sane numbers: all six schemes grow a halo of the
    same M200 to within 30% (the ci zoom barely resolves it), the seed field is amplified or
    kept (eps_mag > 0), the divergence errors are finite."""
    m200 = {}
    for scheme in CLUSTER_SCHEMES:
        run = ci / f"cosmo/standard/{scheme}"
        hist = pd.read_csv(run / "history.csv")
        assert hist["redshift"].iloc[0] == pytest.approx(3.0)
        assert hist["redshift"].iloc[-1] == 0.0
        final = hist.iloc[-1]
        assert final["m200_msun"] > 0 and final["emag_erg_cm3"] > 0
        assert np.isfinite(final["mean_log_divb_error"])
        prof = pd.read_csv(run / "profiles.csv")
        assert (prof["B_gauss"].dropna() > 0).all() and len(prof.dropna()) > 3
        m200[scheme] = final["m200_msun"]
    prof = pd.read_csv(ci / "cosmo/high/pm05_cleaned/profiles.csv")  # Fig. 10's run
    assert (prof["eta_cm2_s"].dropna() > 0).all()
    fits = pd.read_csv(ci / "cosmo/high/cleaned/emission_fit.csv")  # Fig. 11's run
    assert np.isfinite(fits["slope"]).all() and (fits["L_X500"] > 0).all()
    assert max(m200.values()) / min(m200.values()) < 1.3, m200


def test_a_killed_run_resumes_from_its_last_snapshot(tmp_path):
    """A job killed after writing snapshots leaves no output (Snakemake reruns it) but keeps its
    work folder, from which the rerun resumes and gives the same diagnostics."""
    work = workflow_copy(tmp_path)
    target = "results/ci/idealized/sod/hydro/final.h5"
    run = snakemake(work, target, "--cores", "1", "--config", "scale=ci")
    assert run.returncode == 0, run.stderr[-3000:]
    folder = work / "results/ci/idealized/sod/hydro"
    before = pd.read_csv(folder / "diagnostics.csv")
    # the state a kill after the last snapshot leaves: the solver's work folder, no outputs
    (folder / "work").mkdir()
    shutil.copy(folder / "params.yaml", folder / "work/inputs.txt")  # the stamp of its inputs
    for name in ("snapshots", "diagnostics.csv"):
        (folder / name).rename(folder / "work" / name)
    (folder / "final.h5").unlink()
    run = snakemake(work, target, "--cores", "1", "--config", "scale=ci")
    assert run.returncode == 0, run.stderr[-3000:]
    assert "resuming from" in (folder / "run.log").read_text()
    timed = [c for c in ("wall_seconds", "wall_left_seconds", "us_per_update") if c in before]
    pd.testing.assert_frame_equal(pd.read_csv(folder / "diagnostics.csv").drop(columns=timed),
                                  before.drop(columns=timed))
    assert not (folder / "work").exists()
    # a work folder of other inputs is not resumed
    (folder / "work").mkdir()
    (folder / "work/inputs.txt").write_text("another run")
    (folder / "final.h5").unlink()
    run = snakemake(work, target, "--cores", "1", "--config", "scale=ci")
    assert run.returncode == 0 and "resuming" not in (folder / "run.log").read_text()


def test_make_reproduce_resumes_after_a_kill(tmp_path):
    """A Snakemake killed by SIGKILL leaves its lock, and plain `snakemake` refuses to start.
    `make reproduce` (workflow/reproduce.py) refuses too while that Snakemake, or a job it
    left running, works in the folder, naming it; once none does, it removes the lock and
    resumes."""
    sys.path.insert(0, str(REPO / "workflow"))
    from reproduce import running_here
    (tmp_path / "job.py").write_text(
        "import pathlib, time\nwhile not pathlib.Path('go').exists():\n    time.sleep(0.1)\n"
        "pathlib.Path(snakemake.output[0]).touch()\n")
    (tmp_path / "Snakefile").write_text('rule all:\n    output: "done"\n    script: "job.py"\n')
    reproduce = [sys.executable, str(REPO / "workflow/reproduce.py"), "--cores", "1"]
    first = subprocess.Popen(SNAKEMAKE + ["--cores", "1"], cwd=tmp_path, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    locks = tmp_path / ".snakemake/locks"

    def job():
        return [pid for pid, cmd in running_here(tmp_path) if ".snakemake/scripts/" in cmd]
    try:
        for _ in range(600):  # until the job runs
            if job():
                break
            time.sleep(0.1)
        assert job() and any(locks.iterdir())
        busy = subprocess.run(reproduce, cwd=tmp_path, capture_output=True, text=True)
        assert busy.returncode != 0 and f"PID {first.pid}:" in busy.stderr, busy.stderr
        os.kill(first.pid, signal.SIGKILL)  # Snakemake alone: its job is left running
        first.wait()
        left = subprocess.run(reproduce, cwd=tmp_path, capture_output=True, text=True)
        assert left.returncode != 0 and f"PID {job()[0]}:" in left.stderr, left.stderr
        plain = snakemake(tmp_path, "--cores", "1")
        assert plain.returncode != 0 and "cannot be locked" in plain.stdout + plain.stderr
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(first.pid, signal.SIGKILL)  # whatever of it is left
    for _ in range(100):
        if not running_here(tmp_path):
            break
        time.sleep(0.1)
    (tmp_path / "go").touch()
    again = subprocess.run(reproduce, cwd=tmp_path, capture_output=True, text=True)
    assert again.returncode == 0, again.stdout[-2000:] + again.stderr[-3000:]
    assert "removing the lock" in again.stdout and (tmp_path / "done").exists()
    assert not (locks.is_dir() and any(locks.iterdir()))


def test_reproduce_knows_the_workflow_processes():
    """What keeps a lock live: Snakemake, its script jobs and the solver runs they start
    (workflow/scripts/run_solver.py's command), which outlive a killed Snakemake; not a
    `tail -f` of its log or a tmux session named after it."""
    sys.path.insert(0, str(REPO / "workflow"))
    from reproduce import is_workflow_process
    live = [[".venv/bin/python3", ".venv/bin/snakemake", "--cores", "2"],
            [sys.executable, "-m", "snakemake", "--cores", "2"],
            ["/bin/bash", "-c", "set -euo pipefail; python .snakemake/scripts/tmp1.run_solver.py"],
            [sys.executable, "-m", "solver", "run", "results/p.yaml", "--out", "results/work"]]
    other = [["tail", "-f", ".snakemake/log/1.snakemake.log"], ["tmux", "new", "-s", "snakemake"],
             [sys.executable, "-m", "pytest", "tests/test_workflow.py"]]
    assert all(map(is_workflow_process, live)) and not any(map(is_workflow_process, other))


def test_impossible_zoom_target_fails_before_any_job(tmp_path):
    work = workflow_copy(tmp_path)
    ci = work / "config/scales/ci.yaml"
    ci.write_text(ci.read_text().replace("target_m200_msun: 2.0e+13", "target_m200_msun: 1.0e+12"))
    run = snakemake(work, "--cores", "2", "--config", "scale=ci")
    out = run.stdout + run.stderr
    assert run.returncode != 0 and "target_m200_msun" in out, out
    assert not (work / "results").exists()


@pytest.mark.parametrize("scale", ["ci", "laptop", "paper"])
def test_dry_run(copy, scale):
    run = snakemake(copy, "-n", "--config", f"scale={scale}")
    assert run.returncode == 0, run.stderr[-3000:]
    assert "run_idealized" in run.stdout + run.stderr


def test_slurm_profile_dry_run(copy):
    """The paper scale on SLURM: the profile's executor plans every job with its resources."""
    shutil.copytree(REPO / "profiles", copy / "profiles", dirs_exist_ok=True)
    run = snakemake(copy, "-n", "--workflow-profile", "profiles/slurm", "--config", "scale=paper")
    assert run.returncode == 0, run.stderr[-3000:]
    assert "run_cosmo" in run.stdout + run.stderr


def test_scorecard(ci):
    """The DAG scores every claim at the ci scale: each row has a verdict of the three, a reason
    where it does not hold, and the summary names the file."""
    card = pd.read_csv(ci / "claims.csv", keep_default_na=False)
    assert len(card) >= 28
    assert set(card["verdict"]) <= {"holds", "does not hold", "not comparable at this scale"}
    assert ((card["reason"] == "") == (card["verdict"] == "holds")).all()
    # the ci cluster (2e13 Msun) is not the paper's: its absolute amplitudes do not compare
    lx = card[card["claim"].str.startswith("L_X,500")].iloc[0]
    assert lx["verdict"] == "not comparable at this scale" and "M200" in lx["reason"]
    assert "Scorecard of the paper's claims: results/ci/claims.csv" in \
        (ci / "snakemake.out").read_text()


def test_docs_from_a_finished_dag(ci, tmp_path):
    """`make docs` copies the paper's figures and writes the scorecard table into claims.md and
    between the README's markers, keeping the rest of the README."""
    from solver.figures import docs
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{docs.SCORECARD_BEGIN}\nto be replaced\n{docs.SCORECARD_END}\n"
                      "rest\n")
    docs.write(ci, tmp_path / "figures", readme)
    assert sorted(p.stem for p in (tmp_path / "figures").glob("*.png")) == \
        sorted(docs.PAPER_FIGURES)
    card = pd.read_csv(ci / "claims.csv", keep_default_na=False)
    table = (tmp_path / "figures" / "claims.md").read_text()
    assert table.count("\n| ") == len(card) + 1  # the header and a row per claim
    text = readme.read_text()
    assert text.startswith("intro\n") and text.endswith("rest\n")
    assert "to be replaced" not in text
    assert table in text


def test_docs_name_the_figures_not_made(ci, tmp_path):
    """A DAG without the high runs makes no Figs 9-11: `make docs` copies the others, removes
    those of an earlier call and names them above the scorecard."""
    from solver.figures import docs
    results = tmp_path / "results"
    shutil.copytree(ci / "figures", results / "figures")
    shutil.copy(ci / "claims.csv", results)
    absent = ["fig09_cluster_maps_high", "fig10_resistivity_profiles", "fig11_emission"]
    out = tmp_path / "figures"
    out.mkdir()
    (out / f"{absent[0]}.png").write_bytes(b"stale")
    for name in absent:
        (results / "figures" / f"{name}.png").unlink()
    readme = tmp_path / "README.md"
    readme.write_text(f"{docs.SCORECARD_BEGIN}\n{docs.SCORECARD_END}\n")
    _, made = docs.write(results, out, readme)
    assert made == len(docs.PAPER_FIGURES) - 3
    assert sorted(p.stem for p in out.glob("*.png")) == \
        sorted(set(docs.PAPER_FIGURES) - set(absent))
    assert f"Not made in this run (their runs are not configured): {', '.join(absent)}." in \
        readme.read_text()


def test_without_the_high_runs(copy):
    """`resolutions: [standard]` plans no high zoom or run and no Fig. 9-11, and still the
    scorecard; a list without `standard` is refused before any job."""
    run = snakemake(copy, "-n", "--config", "scale=ci", "resolutions=[standard]")
    out = run.stdout + run.stderr
    assert run.returncode == 0, out[-3000:]
    assert "cosmo/high" not in out and "ics/high" not in out and "fig09" not in out
    assert "rule claims:" in out and "cosmo/standard/cleaned" in out
    run = snakemake(copy, "-n", "--config", "scale=ci", "resolutions=[high]")
    assert run.returncode != 0 and "key 'resolutions'" in run.stdout + run.stderr


def test_report(ci):
    """`snakemake --report` bundles every figure with its caption into one HTML file."""
    work = ci.parents[1]
    run = snakemake(work, "--report", "report.html", "--config", "scale=ci",
                    f"sweep={{sigma: {CI_SWEEP}}}")
    assert run.returncode == 0, run.stderr[-3000:]
    assert (work / "report.html").stat().st_size > 100_000


def test_lint(copy):
    run = snakemake(copy, "--lint", "--config", "scale=ci")
    assert run.returncode == 0, run.stdout + run.stderr


@pytest.mark.parametrize("setting, key", [
    ("schemes=[standard,unknown_scheme]", "schemes[1]"),
    ("sigma=0", "sigma"),
    ("sigma=-1.5", "sigma"),
    ("scale=huge", "scale"),
    ("sigma=abc", "sigma"),
])
def test_bad_config_fails_before_any_job(tmp_path, setting, key):
    work = workflow_copy(tmp_path)
    run = snakemake(work, "--cores", "2", "--config", setting)
    out = run.stdout + run.stderr
    assert run.returncode != 0
    assert f"key '{key}'" in out, out
    assert "Building DAG" not in out and not (work / "results").exists()


def test_numbers_without_a_dot_or_a_signed_exponent(tmp_path):
    """`1e-6`, `2e-1` (YAML 1.1 strings) are numbers in config/config.yaml, in a scale file (a
    run's params and a schema-checked key), nested in --config and in a path level key~value:
    the parameter files written (rule run_params only, no simulation) hold floats."""
    from solver.params import load
    from solver.setups import resolve

    work = workflow_copy(tmp_path)
    cfg = work / "config/config.yaml"
    cfg.write_text(cfg.read_text().replace("\nsigma: 1.0\n", "\nsigma: 1e-6\n"))
    ci = work / "config/scales/ci.yaml"
    text = ci.read_text().replace("B_comoving_gauss: 1.0e-11", "B_comoving_gauss: 1e-11")
    sod = "params: {resolution: 200, t_end: 0.2,"
    ci.write_text(text.replace(sod, sod.replace("0.2,", "2e-1, h_tolerance: 1e-6,")))
    assert "1e-6" in cfg.read_text() and "h_tolerance: 1e-6" in ci.read_text()
    run = "results/ci/idealized/{}/params.yaml"
    targets = {"sod/hydro": ("h_tolerance", 1e-6), "orszag_tang/cleaned": ("sigma", 1e-6),
               "orszag_tang/cleaned/sigma~2E-1": ("sigma", 0.2)}
    out = snakemake(work, *[run.format(t) for t in targets], "--cores", "1", "--config",
                    "scale=ci", "sweep={sigma: [1e-6, 5E-1]}")
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    for target, (key, value) in targets.items():
        p = load(work / run.format(target))
        assert isinstance(p[key], float) and p[key] == value, (target, p[key])
        resolve(p)
    assert load(work / run.format("sod/hydro"))["t_end"] == 0.2


def test_sweep_runs_take_their_setup_sweep_entry(tmp_path):
    """A setup's `sweep` entry in the scale file (here the Orszag-Tang resolution) reaches the
    parameter files of the sigma sweep's runs (path level sigma~value) and no other run's (rule
    run_params only, no simulation)."""
    from solver.params import load

    work = workflow_copy(tmp_path)
    ci = work / "config/scales/ci.yaml"
    ot = "    maps: {pixels: 128, resources: {mem_mb: 1000, runtime: 5}}\n  blast:"
    assert ci.read_text().count(ot) == 1
    ci.write_text(ci.read_text().replace(ot, ot.replace("\n  blast:", "\n    sweep: {params: "
                                                        "{resolution: 32}}\n  blast:")))
    run = "results/ci/idealized/orszag_tang/{}/params.yaml"
    targets = {"cleaned/sigma~0.5": 32, "standard": 64}
    out = snakemake(work, *[run.format(t) for t in targets], "--cores", "1", "--config",
                    "scale=ci", "sweep={sigma: [0.5, 1.0]}")
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    for target, resolution in targets.items():
        p = load(work / run.format(target))
        assert p["resolution"] == resolution, (target, p["resolution"])
    assert load(work / run.format("cleaned/sigma~0.5"))["sigma"] == 0.5
