"""A cosmological run from particle initial conditions in a snapshot file (the parent sphere or
the zoomed cluster of solver/ics, written by ``python -m solver ics``): the file gives the
particles at its redshift and cosmology, which the run's ``z_start`` and ``cosmology`` must
equal (the file's B is the seed field; alpha_AV starts at alpha_av_min)."""
import h5py
import numpy as np
from astropy import units as u

from .. import io
from ..params import Key, ParamError
from ..units import COSMO

KEYS = {
    "ics_file": Key("results/laptop/ics/standard/particles.h5",
                    "the path of a particle-IC snapshot (solver/ics; the default is the laptop "
                    "scale's standard zoom)",
                    lambda v: isinstance(v, str) and len(v) > 0),
}
# the paper's constant resistivity (sec. 4, scheme `constant` only), physical
ETA_CONSTANT = 6.4e27 * u.cm ** 2 / u.s
DEFAULTS = {"dimension": 3, "gravity": True, "G": COSMO.G, "z_start": 60.0, "z_end": 0.0,
            "pm_mesh": 64, "scheme": "hydro", "n_diagnostics": 100,
            "eta": COSMO.to_code(ETA_CONSTANT)}


def make_state(p):
    path = p["ics_file"]
    try:
        with h5py.File(path, "r") as f:
            hdr = dict(f["Header"].attrs)
    except OSError as err:
        raise ParamError(f"parameter 'ics_file' = {path!r}: cannot be read ({err})") from None
    z = float(hdr.get("Redshift", np.nan))
    if not np.isclose(z, p["z_start"], rtol=1e-9, atol=1e-9):
        raise ParamError(f"parameter 'z_start' = {p['z_start']} is not allowed: the ICs in "
                         f"{path!r} are at z = {z}")
    file_cosmo = {"h": hdr.get("HubbleParam"), "omega_m": hdr.get("Omega0"),
                  "omega_b": hdr.get("OmegaBaryon")}
    for key, value in file_cosmo.items():
        if value is None or not np.isclose(value, p["cosmology"][key]):
            raise ParamError(f"parameter 'cosmology' has {key} = {p['cosmology'][key]}: the ICs "
                             f"in {path!r} have {value}")
    state, _ = io.read_snapshot(path)
    state.alpha[state.gas] = p["alpha_av_min"]
    return state
