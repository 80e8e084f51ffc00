"""What a run of the DAG cost and what it found: each stage's jobs and time, each simulation's
wall, CPU and updates, and the halos (the parent's selected one, the DM-only checks, every
cluster run at z = 0), from the Snakemake logs and the files the jobs wrote.

    python benchmarks/dag_report.py [--workdir .] [--scale laptop] [--log LOG ...]

Job times come from the log's timestamps (1 s resolution; a job's start is the line that
announces it, its end the "Finished jobid" line), CPU from the `benchmark.tsv` of the jobs that
write one (the simulations: cpu_time counts every thread). The DAG's wall time is the span from
the first job's start to the last job's end in each log given (default: the newest log), summed
over the logs, so a run resumed by a second `snakemake` call adds only its own span. A
simulation killed with its DAG resumes from its last checkpoint in the next call: the compute
it had checkpointed (its diagnostics' wall_seconds, which carry across the resume, beyond the
wall of its last attempt in benchmark.tsv) ran from its start in the first log, so that log's
span reaches at least that far (for a run killed more than once, all of it is placed in the
first log: an overestimate). The work lost since the checkpoint is not counted. A run's wall
and CPU are those of its last attempt; its microseconds per update are its own clock's over
all its updates.
`core-min` is a stage's wall time weighted by its jobs' threads: with 2 cores, half of it is
the stage's share of the span. Markdown tables on stdout, for the notes and benchmarks/*.md.
"""
import argparse
import json
import re
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
RULE = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):$")
FINISHED = re.compile(r"^Finished jobid: (\d+)")


def parse_log(path):
    """The jobs of one Snakemake log: jobid -> {rule, start, end, threads, wildcards,
    benchmark}; end is None for a job the log does not see finish."""
    jobs, stamp, current = {}, None, None
    for line in Path(path).read_text().splitlines():
        line = line.strip()
        if m := STAMP.match(line):
            stamp = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            current = None
        elif m := RULE.match(line):
            current = {"rule": m.group(1), "start": stamp, "end": None, "threads": 1,
                       "wildcards": {}, "benchmark": None}
        elif m := FINISHED.match(line):
            if int(m.group(1)) in jobs:
                jobs[int(m.group(1))]["end"] = stamp
        elif current is not None and ":" in line:
            key, value = (s.strip() for s in line.split(":", 1))
            if key == "jobid":
                jobs[int(value)] = current
            elif key == "threads":
                current["threads"] = int(value)
            elif key == "benchmark":
                current["benchmark"] = value
            elif key == "wildcards":
                current["wildcards"] = dict(kv.split("=", 1) for kv in value.split(", "))
    return jobs


def stage(job, rule_files):
    """The stage a job belongs to: the simulations by kind, the other jobs by their rules file."""
    wc, rule = job["wildcards"], job["rule"]
    if rule in ("run_cosmo", "run_idealized") and "sigma~" in wc.get("variant", ""):
        return f"sigma sweep runs: {wc.get('setup', 'cluster')}"
    if rule == "run_cosmo":
        return f"cluster runs: {wc['resolution']}"
    if rule == "run_idealized":
        return f"idealised runs: {wc['setup']}"
    return rule_files.get(rule, "Snakefile")


def rule_files(workdir):
    """rule name -> the stem of the workflow/rules/*.smk file that defines it."""
    names = {}
    for path in sorted(Path(workdir, "workflow/rules").glob("*.smk")):
        for m in re.finditer(r"^(?:rule|checkpoint) (\w+):", path.read_text(), re.M):
            names[m.group(1)] = path.stem
    return names


def job_table(jobs, workdir, files):
    """One row per job attempt (log, start, end); the files of a simulation (its benchmark and
    diagnostics) are read for its last finished attempt only."""
    rows = []
    for job in jobs:
        rows.append({"stage": stage(job, files), "rule": job["rule"], "log": job["log"],
                     "job": job["rule"] + repr(sorted(job["wildcards"].items())),
                     "start": job["start"], "end": job["end"],
                     "wall_s": (job["end"] - job["start"]).total_seconds() if job["end"]
                     else np.nan, "threads": job["threads"], "benchmark": job["benchmark"],
                     "run_wall_s": np.nan, "cpu_s": np.nan, "clock_s": np.nan, "updates": np.nan})
    table = pd.DataFrame(rows)
    last = table[table.end.notna() & table.benchmark.notna()].drop_duplicates("job", keep="last")
    for i, bench in zip(last.index, last.benchmark):
        if Path(workdir, bench).exists():
            b = pd.read_csv(Path(workdir, bench), sep="\t").iloc[-1]
            table.loc[i, ["run_wall_s", "cpu_s"]] = b["s"], b["cpu_time"]
        diag = Path(workdir, bench).with_name("diagnostics.csv")
        if diag.exists():  # the run's own clock, carried across a resume
            d = pd.read_csv(diag).iloc[-1]
            table.loc[i, ["clock_s", "updates"]] = d["wall_seconds"], d["n_updates"]
    return table


def span(table):
    """The DAG's wall time: each log's span, reaching at least to where a simulation killed in
    it had computed its checkpointed part (module docstring), summed over the logs."""
    done = table[table.clock_s.notna()].set_index("job")
    before = (done.clock_s - done.run_wall_s).clip(lower=0.0)
    killed = table[table.end.isna() & table.job.isin(before.index)].drop_duplicates("job")
    reach = killed.start + pd.to_timedelta(before[killed.job].to_numpy(), unit="s")
    total = 0.0
    for log, g in table.groupby("log"):
        ends = [*g.end.dropna(), *reach[killed.log == log]]
        if ends:
            total += (max(ends) - g.start.min()).total_seconds()
    return total


def print_stages(table, span_s):
    print("| stage | jobs | wall min (sum of jobs) | core-min | CPU min (benchmarked) |")
    print("|---|---|---|---|---|")
    table = table.assign(core_s=table.wall_s * table.threads)
    order = table.groupby("stage").core_s.sum().sort_values(ascending=False).index
    for name, g in ((name, table[table.stage == name]) for name in order):
        cpu = f"{g.cpu_s.sum() / 60:.1f}" if g.cpu_s.notna().any() else "-"
        print(f"| {name} | {g.job.nunique()} | {g.wall_s.sum() / 60:.1f} | "
              f"{g.core_s.sum() / 60:.1f} | {cpu} |")
    finished = set(table.job[table.wall_s.notna()])
    killed = table.wall_s.isna()  # in its log; rerun in a later one if it finished there
    rerun = int(table.job[killed].drop_duplicates().isin(finished).sum())
    unfinished = table.job.nunique() - len(finished)
    print(f"\nDAG wall time (span of the logs): **{span_s / 60:.1f} min ({span_s / 3600:.2f} h)**; "
          f"{table.job.nunique()} jobs" + (f", {rerun} killed and rerun" if rerun else "")
          + (f", {unfinished} not finished" if unfinished else ""))


def print_runs(table):
    """Each simulation: its last attempt's wall and CPU (benchmark.tsv), its updates, and its
    own clock's microseconds per update."""
    print("\n| run | threads | wall s | CPU s | updates | wall us per update |")
    print("|---|---|---|---|---|---|")
    for row in table[table.updates.notna()].itertuples():
        run = Path(row.benchmark).parent
        print(f"| {run.relative_to(run.parts[0])} | {row.threads} | "
              + " | ".join("-" if np.isnan(x) else f"{x:{f}}" for x, f in
                           ((row.run_wall_s, ".0f"), (row.cpu_s, ".0f"), (row.updates, ".3g"),
                            (row.clock_s / row.updates * 1e6, ".1f"))) + " |")


def print_halos(results):
    """The parent's selected halo, each DM-only check, and every cluster run at z = 0."""
    def centre(c):
        return "(" + ", ".join(f"{x:.0f}" for x in c) + ")"
    chosen = Path(results, "ics/halo.json")
    if not chosen.exists():
        return
    h = json.loads(chosen.read_text())
    check = np.asarray(h["zoom_centre_kpc"])
    print(f"\nParent's selected halo: candidate {h['candidate']}, M200 = {h['m200_msun']:.4g} "
          f"Msun, {h['n200']} particles within r200 = {h['r200_kpc']:.0f} kpc, centre "
          f"{centre(h['centre_kpc'])} kpc; masks {h['mask_cells']} cells.")
    print("\n| run | M200 (Msun) | r200 (kpc) | centre (kpc) | from the check's centre (kpc) |")
    print("|---|---|---|---|---|")
    for verdict in sorted(Path(results, "ics").glob("candidate_*/verdict.json")):
        v = json.loads(verdict.read_text())
        status = "qualifies" if v["qualifies"] else v["reason"]
        print(f"| DM-only check, candidate {v['candidate']} ({status}) | {v['m200_msun']:.4g} | "
              f"{v['r200_kpc']:.0f} | {centre(v['centre_kpc'])} | - |")
    for history in sorted(Path(results, "cosmo").glob("*/*/history.csv")):
        z0 = pd.read_csv(history).iloc[-1]
        c = z0[["centre_x_kpc", "centre_y_kpc", "centre_z_kpc"]].to_numpy(float)
        print(f"| {history.parent.relative_to(results)} (z = {z0.redshift:.2g}) | "
              f"{z0.m200_msun:.4g} | {z0.r200_kpc:.0f} | {centre(c)} | "
              f"{np.linalg.norm(c - check):.0f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", default=".", help="the workflow's directory")
    ap.add_argument("--scale", default="laptop")
    ap.add_argument("--log", nargs="*", help="Snakemake logs (default: the newest)")
    a = ap.parse_args()
    logs = a.log or sorted(Path(a.workdir, ".snakemake/log").glob("*.snakemake.log"))[-1:]
    jobs = []
    for log in logs:
        jobs += [{**job, "log": str(log)} for job in parse_log(log).values()]
    table = job_table(jobs, a.workdir, rule_files(a.workdir))
    print_stages(table, span(table))
    print_runs(table)
    print_halos(Path(a.workdir, "results", a.scale))


if __name__ == "__main__":
    main()
