"""`make reproduce`: the whole DAG, started or resumed.

    python workflow/reproduce.py [snakemake arguments]

A Snakemake process killed without its clean-up (SIGKILL, a power loss, a closed session)
leaves its lock in `.snakemake/locks`, and the next `snakemake` in the folder refuses to start
("Directory cannot be locked"), though the run itself would resume: the profile reruns
incomplete jobs, and each simulation resumes from its work folder. Snakemake cannot tell a
stale lock from a live one. This can: when no other process working in this folder has
`snakemake` in its command line (the main process and every job it started: their scripts run
from `.snakemake/scripts/`), the lock is stale and `snakemake --unlock` removes it before the
run. When one has, it stops with that process's PID and leaves the lock alone, so two runs
never write the same files. Processes are read with psutil, which Snakemake itself requires.
"""
import os
import subprocess
import sys
from pathlib import Path

import psutil

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def running_here(folder):
    """The other processes whose working directory is folder and whose command line names
    snakemake: (pid, command line) pairs."""
    folder = os.path.realpath(folder)
    own = {os.getpid(), *(p.pid for p in psutil.Process().parents())}
    found = []
    for p in psutil.process_iter(["cmdline", "cwd"]):
        cmd, cwd = p.info["cmdline"], p.info["cwd"]  # None where access is denied
        if p.pid in own or not cmd or not cwd or os.path.realpath(cwd) != folder:
            continue
        if any("snakemake" in arg for arg in cmd):
            found.append((p.pid, " ".join(cmd)))
    return found


def main(args):
    folder = Path.cwd()
    locks = folder / ".snakemake" / "locks"
    if locks.is_dir() and any(locks.iterdir()):
        others = running_here(folder)
        if others:
            lines = "\n".join(f"  PID {pid}: {cmd}" for pid, cmd in others)
            sys.exit(f"reproduce: Snakemake is already running in {folder}:\n{lines}\n"
                     "Wait for it to end, or stop it; a later `make reproduce` resumes.")
        print(f"reproduce: no Snakemake runs in {folder}; removing the lock a killed run left",
              flush=True)
        unlock = subprocess.run(SNAKEMAKE + ["--unlock"])
        if unlock.returncode:
            return unlock.returncode
    return subprocess.run(SNAKEMAKE + list(args)).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
