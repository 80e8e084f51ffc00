"""Snapshots (HDF5, GADGET/SWIFT layout, ../shared/design/contracts.md) and diagnostics tables.

Every file is written under a temporary name in the same folder and renamed when complete
(os.replace is atomic), so a killed run never leaves a half-written file under a final name.
A snapshot holds the whole particle state at a synchronisation point, so any snapshot is a
checkpoint: ``read_snapshot`` gives back a State that continues the run bit for bit.
"""
import contextlib
import hashlib
import json
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from . import __version__
from .schemes import SCHEMES
from .state import Box, State
from .units import IDEALISED

# contract name -> (state array, dtype)
GAS_DATASETS = {
    "Coordinates": ("pos", "f8"), "Velocities": ("vel", "f8"), "Masses": ("mass", "f8"),
    "ParticleIDs": ("ids", "i8"), "SmoothingLength": ("h", "f8"), "Density": ("rho", "f8"),
    "InternalEnergy": ("u", "f8"), "AlphaAV": ("alpha", "f8"), "AlphaU": ("alpha_u", "f8"),
    "TimeBin": ("timebin", "i1"), "Boundary": ("frozen", "u1"),
}
# the gas's SPH evaluation at the synchronisation point, which the next interval's opening
# kick and timesteps reuse (integrate.Simulation.forces), so a resumed run repeats it exactly
SPH_RATE_DATASETS = {
    "HydroAcceleration": ("acc_hydro", "f8"), "InternalEnergyRate": ("dudt", "f8"),
    "GradHTerm": ("omega", "f8"), "VelocityDivergence": ("divv", "f8"),
    "SignalVelocity": ("vsig", "f8"), "LaplacianInternalEnergy": ("lap_u", "f8"),
}
DM_DATASETS = {
    "Coordinates": ("pos", "f8"), "Velocities": ("vel", "f8"), "Masses": ("mass", "f8"),
    "ParticleIDs": ("ids", "i8"), "TimeBin": ("timebin", "i1"),
}
# self-gravity; the tree acceleration is the |a_old| of the relative opening criterion, so a
# resumed run opens the same nodes as the uninterrupted one
GRAVITY_DATASETS = {"Softening": ("soft", "f8"), "Acceleration": ("acc_grav", "f8"),
                    "Potential": ("phi", "f8")}
MHD_DATASETS = {"MagneticField": ("B", "f8"), "DivB": ("divB", "f8"), "Psi": ("psi", "f8"),
                "AlphaB": ("alpha_B", "f8")}
MHD_RATE_DATASETS = {"MagneticFieldRate": ("dBdt", "f8"), "PsiRate": ("dpsidt", "f8")}


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` only if the block succeeds.
    A failed write (a full disk, say) leaves ``path`` as it was, removes the temporary file and
    raises an OSError that names the file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as e:
        raise OSError(e.errno, f"writing {path} failed ({e.strerror or e}); the files written "
                      "before it are kept") from e
    finally:
        if tmp.exists():
            tmp.unlink()


def git_commit():
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).parent, timeout=5)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _attr(value):
    if isinstance(value, (dict, list, tuple)) or value is None:
        return json.dumps(value)
    return value


def write_snapshot(path, state, params, units=IDEALISED.snapshot_attrs, header=None):
    """Write ``state`` with its run ``params`` to ``path`` (atomically): gas as PartType0, dark
    matter as PartType1; ``header`` adds attributes (e.g. the cosmology's)."""
    ng = state.n_gas
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        hdr = f.create_group("Header")
        box = state.box
        npart = np.array([ng, state.n - ng, 0, 0, 0, 0], np.uint32)
        hdr.attrs.update({
            "Time": state.time, "BoxSize": float(box.size[:box.ndim].max()),
            "BoxLo": box.lo, "BoxLengths": box.size, "PeriodicAxes": box.periodic.astype(np.int8),
            "Dimension": box.ndim, "NumPart_ThisFile": npart, "NumPart_Total": npart,
            "NumPart_Total_HighWord": np.zeros(6, np.uint32), "MassTable": np.zeros(6),
            "NumFilesPerSnapshot": 1, "Flag_DoublePrecision": 1,
            "Periodic": int(box.periodic[:box.ndim].any()), "Gamma": state.gamma,
            **(header or {}),
        })
        f.create_group("Units").attrs.update(units)
        par = f.create_group("Parameters")
        par.attrs.update({k: _attr(v) for k, v in params.items()})
        par.attrs["code_version"] = __version__
        par.attrs["git_commit"] = git_commit()
        cosmological = "HubbleParam" in (header or {})
        if cosmological:  # pynbody reads the cosmology here, not from the header
            par.attrs.update({k: header[k] for k in TOOL_COSMOLOGY})
        gas = f.create_group("PartType0")
        # a run writes its scheme's fields and rates; initial conditions (no scheme) every field
        # they set
        run = "scheme" in params
        mhd = SCHEMES[params["scheme"]].mhd if run else bool(state.B.any())
        fields = GAS_DATASETS | (MHD_DATASETS if mhd else {})
        if run:
            fields |= SPH_RATE_DATASETS | (MHD_RATE_DATASETS if mhd else {})
        for name, (key, dtype) in fields.items():
            gas.create_dataset(name, data=state.arrays[key][:ng].astype(dtype))
        if mhd:
            gas.create_dataset("DivBError", data=state.divb_error())
        if params.get("gravity"):
            for name, (key, dtype) in GRAVITY_DATASETS.items():
                gas.create_dataset(name, data=state.arrays[key][:ng].astype(dtype))
        if ng < state.n:
            dm = f.create_group("PartType1")
            for name, (key, dtype) in (DM_DATASETS | GRAVITY_DATASETS).items():
                dm.create_dataset(name, data=state.arrays[key][ng:].astype(dtype))
        if cosmological:  # physical values: no factors of a or h (EAGLE/SWIFT convention)
            for group in f.values():
                if isinstance(group, h5py.Group) and group.name.startswith("/PartType"):
                    for dataset in group.values():
                        dataset.attrs.update({"aexp-scale-exponent": 0.0, "h-scale-exponent": 0.0})


def yt_load_kwargs(path):
    """The arguments that make yt's GadgetHDF5 frontend read a snapshot right:
    ``yt.load(path, **yt_load_kwargs(path))``. yt ignores /Units and, for a cosmological run,
    takes lengths as comoving kpc/h; physical (value, unit) tuples and the box fix both."""
    with h5py.File(path, "r") as f:
        un, hd = f["Units"].attrs, f["Header"].attrs
        unit_base = {"length": (float(un["UnitLength_in_cm"]), "cm"),
                     "velocity": (float(un["UnitVelocity_in_cm_per_s"]), "cm/s"),
                     "mass": (float(un["UnitMass_in_g"]), "g"),
                     "specific_energy": (float(un["UnitVelocity_in_cm_per_s"]) ** 2,
                                         "cm**2/s**2"),
                     "magnetic": (float(un["UnitMagneticField_in_gauss"]), "gauss")}
        lo = np.asarray(hd["BoxLo"], float)
        bbox = np.stack([lo, lo + np.asarray(hd["BoxLengths"], float)], axis=1)
    return {"unit_base": unit_base, "bounding_box": bbox}


def read_params(path):
    with h5py.File(path, "r") as f:
        return {k: _decode(v) for k, v in f["Parameters"].attrs.items()}


def _decode(v):
    if isinstance(v, bytes):
        v = v.decode()
    if isinstance(v, str):
        try:
            return json.loads(v)
        except ValueError:
            return v
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_snapshot(path):
    """Read a snapshot back into a State (all evolved fields) and its parameters."""
    with h5py.File(path, "r") as f:
        hdr = f["Header"].attrs
        box = Box(int(hdr["Dimension"]), np.array(hdr["BoxLo"], float),
                  np.array(hdr["BoxLengths"], float), np.array(hdr["PeriodicAxes"], bool))
        ng, ndm = (int(x) for x in hdr["NumPart_Total"][:2])
        state = State.allocate(ng + ndm, box, float(hdr["Gamma"]), n_gas=ng)
        state.time = float(hdr["Time"])
        for group, datasets, part in (
                ("PartType0", GAS_DATASETS | MHD_DATASETS | SPH_RATE_DATASETS | MHD_RATE_DATASETS
                 | GRAVITY_DATASETS, slice(0, ng)),
                ("PartType1", DM_DATASETS | GRAVITY_DATASETS, slice(ng, ng + ndm))):
            for name, (key, _) in datasets.items():
                if group in f and name in f[group]:
                    state.arrays[key][part] = f[group][name][...]
        params = {k: _decode(v) for k, v in f["Parameters"].attrs.items()}
    return state, params


def holds_sph_rates(path):
    """Whether a snapshot holds the gas's SPH rates (SPH_RATE_DATASETS, and MHD_RATE_DATASETS
    beside a magnetic field), which the first interval of a run resumed from it reuses; older
    snapshots do not, and the run then evaluates them afresh."""
    with h5py.File(path, "r") as f:
        gas = f.get("PartType0", {})
        needed = SPH_RATE_DATASETS | (MHD_RATE_DATASETS if "MagneticField" in gas else {})
        return all(name in gas for name in needed)


def write_table(path, rows):
    """Write a list of dict rows (or a DataFrame) as CSV, atomically."""
    df = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(rows)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)


def read_snapshot_time(path):
    with h5py.File(path, "r") as f:
        return float(f["Header"].attrs["Time"])


def input_digests(params):
    """``{key}_sha256`` of every input file a run reads (parameters named ``*_file``): stored
    with the run's parameters, they name the bytes a snapshot came from and make a resume from
    rewritten initial conditions a parameter mismatch."""
    digests = {}
    for key, value in params.items():
        if key.endswith("_file") and isinstance(value, str) and Path(value).is_file():
            sha = hashlib.sha256()
            with open(value, "rb") as f:
                for block in iter(lambda: f.read(1 << 22), b""):
                    sha.update(block)
            digests[f"{key}_sha256"] = sha.hexdigest()
    return digests


# /Parameters copies of the header's cosmology (for pynbody), derived from `cosmology`
TOOL_COSMOLOGY = ("HubbleParam", "Omega0", "OmegaLambda", "OmegaBaryon")
RUN_INDEPENDENT = ("threads", "checkpoint_seconds", "code_version", "git_commit", *TOOL_COSMOLOGY)


def comparable(params):
    """The parameters that determine a run's result (for checking a resume is the same run)."""
    return {k: json.dumps(v, sort_keys=True) for k, v in params.items() if k not in RUN_INDEPENDENT}


def read_rows(path, until):
    """Rows of a diagnostics table up to time ``until`` (those a resumed run keeps)."""
    if not Path(path).exists():
        return []
    df = pd.read_csv(path)
    return df[df["time"] <= until * (1 + 1e-12)].to_dict("records")
