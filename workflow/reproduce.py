"""`make reproduce`: the whole DAG, started or resumed.

    python workflow/reproduce.py [snakemake arguments]

A Snakemake process killed without its clean-up (SIGKILL, a power loss, a closed session)
leaves its lock in `.snakemake/locks`, and the next `snakemake` in the folder refuses to start
("Directory cannot be locked"), though the run itself would resume: the profile reruns
incomplete jobs, and each simulation resumes from its work folder. Snakemake cannot tell a
stale lock from a live one. This tells them apart on this host: the lock is live while a
process other than this one and its parents works in the folder (its working directory) and is
Snakemake itself (`snakemake` as its program or `-m snakemake`), one of its jobs (a script
under `.snakemake/scripts/`) or a solver run (`-m solver`), which outlives a killed Snakemake.
A process whose working directory cannot be read (another user's) counts as working here if
it is one of those. While one lives, this refuses and names it; otherwise `snakemake --unlock`
removes the stale lock before the run. Processes are read with psutil (Snakemake requires it).
Not seen: runs on other hosts sharing the folder (a cluster's login and compute nodes) or in
containers; there, unlock by hand (`snakemake --unlock`) once sure that none runs.
"""
import os
import subprocess
import sys
from pathlib import Path

import psutil

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def is_workflow_process(cmd):
    """Whether a command line is Snakemake, one of its script jobs, or a solver run."""
    if any(Path(arg).name == "snakemake" for arg in cmd[:2]):
        return True
    modules = {cmd[i + 1] for i in range(len(cmd) - 1) if cmd[i] == "-m"}
    return bool(modules & {"snakemake", "solver"}) or any(
        ".snakemake/scripts/" in arg for arg in cmd)


def running_here(folder):
    """(pid, command line) of the other workflow processes working in folder, or whose working
    directory cannot be read."""
    folder = os.path.realpath(folder)
    own = {os.getpid(), *(p.pid for p in psutil.Process().parents())}
    found = []
    for p in psutil.process_iter(["cmdline", "cwd"]):
        cmd, cwd = p.info["cmdline"], p.info["cwd"]  # cmdline None for zombies, cwd where denied
        if p.pid in own or not cmd or not is_workflow_process(cmd):
            continue
        if cwd is None or os.path.realpath(cwd) == folder:
            found.append((p.pid, " ".join(cmd)))
    return found


def main(args):
    folder = Path.cwd()
    locks = folder / ".snakemake" / "locks"
    if locks.is_dir() and any(locks.iterdir()):
        others = running_here(folder)
        if others:
            lines = "\n".join(f"  PID {pid}: {cmd}" for pid, cmd in others)
            sys.exit(f"reproduce: the workflow is running in {folder}, or a killed Snakemake "
                     f"left these of its processes:\n{lines}\nWait for a live run to end; stop "
                     "left-over ones (kill PID). The next `make reproduce` resumes from the runs' "
                     "checkpoints.")
        print(f"reproduce: no workflow process runs in {folder}; removing the lock a killed "
              "run left", flush=True)
        unlock = subprocess.run(SNAKEMAKE + ["--unlock"])
        if unlock.returncode:
            return unlock.returncode
    os.execv(sys.executable, SNAKEMAKE + list(args))  # signals (Ctrl-C) reach Snakemake itself


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
