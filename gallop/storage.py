"""HDF5 solution files: atomic write, schema-checked read.

Layout: attrs schema, gait, speed, success, solver_status, cot, iterations,
solve_time_s, warm_start, provenance (+ impact_energy_loss_J, mirrored, intervals);
datasets t, q, v, a, u, f, contact, domain, footfall; extra datasets durations,
impulse and, for warm starts, group `solver`: the multipliers lam_x, lam_g in single
precision and the few entries of the decision vector the trajectory does not give
back (x_index, x_value; files before this layout hold the whole x instead).
Datasets are gzip-compressed; files get the mode the umask gives a new file.

Public names: SCHEMA, write_solution, read_solution, atomic_path.
"""

import contextlib
import json
import os
import tempfile
from pathlib import Path

import h5py
import numpy as np

from gallop.errors import StorageError
from gallop.robot import FEET

SCHEMA = "gallop.solution/1"
ATTRS = ("gait", "speed", "success", "solver_status", "cot", "iterations", "solve_time_s",
         "warm_start", "provenance")
MULTIPLIERS = ("lam_x", "lam_g")
COMPRESSION = dict(compression="gzip", compression_opts=4, shuffle=True)
ARRAYS = {"t": 1, "q": 2, "v": 2, "a": 2, "u": 2, "f": 3, "contact": 2, "domain": 1, "footfall": 2}


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside `path`; rename it onto `path` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{path.name}.*.tmp"):  # left by a killed earlier attempt
        stale.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp's 0600 would hide the file from the rest of a cluster's group
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _dataset(group, key, value):
    value = np.asarray(value)
    group.create_dataset(key, data=value, **(COMPRESSION if value.size else {}))  # HDF5 chunks no empty set


def write_solution(path, sol, names, joint_names):
    """Write a solution dict atomically.

    Parameters
    ----------
    sol : dict
        Arrays t (N,), q, v, a (N, 18), u (N, 12), f (N, 4, 3), contact (N, 4),
        domain (N,), footfall (4, 2), durations (8,), impulse (8, 4, 3), optional
        `solver` (a dict of arrays: lam_x, lam_g, x_index, x_value); and the attrs of
        the gallop.solution/1 layout (plus any extra scalar attrs).
    names : list of 18 coordinate names; joint_names : list of 12.
    """
    # HDF5 1.10's object layout: a third smaller here than the oldest one, its chunk
    # index and headers being the bulk of a file of many small datasets
    with atomic_path(path) as tmp, h5py.File(tmp, "w", libver=("v110", "latest")) as h5:
        h5.attrs["schema"] = SCHEMA
        for key, value in sol.get("attrs", {}).items():
            h5.attrs[key] = json.dumps(value) if isinstance(value, (dict, list)) else value
        for key in ("t", "q", "v", "a", "u", "f", "contact", "domain", "footfall",
                    "durations", "impulse"):
            _dataset(h5, key, sol[key])
        for key in ("q", "v", "a"):
            h5[key].attrs["names"] = names
        h5["u"].attrs["names"] = joint_names
        for key in ("f", "footfall", "contact"):
            h5[key].attrs["feet"] = list(FEET)
        if sol.get("solver"):
            grp = h5.create_group("solver")
            for key, value in sol["solver"].items():
                value = np.asarray(value)
                if key in MULTIPLIERS:  # a warm start's: single precision takes the same
                    value = value.astype(np.float32)  # iterations (docs/measurements.md)
                _dataset(grp, key, value)


def _check(h5, path):
    if h5.attrs.get("schema") != SCHEMA:
        raise StorageError(f"{path} is not a gallop solution (schema attr "
                           f"{h5.attrs.get('schema')!r}, expected {SCHEMA!r})")
    missing = [k for k in ATTRS if k not in h5.attrs] + [k for k in ARRAYS if k not in h5]
    if missing:
        raise StorageError(f"{path}: missing {', '.join(missing)}")
    n = h5["t"].shape[0]
    for key, ndim in ARRAYS.items():
        if key != "footfall" and (h5[key].ndim != ndim or h5[key].shape[0] != n):
            raise StorageError(f"{path}: dataset {key} has shape {h5[key].shape}, "
                               f"expected {ndim} dims with {n} rows")


def read_solution(path):
    """Read and check a solution file; StorageError if missing, corrupt or foreign.

    Returns
    -------
    dict with the arrays, 'attrs' (provenance decoded), and 'solver' if stored.
    """
    path = Path(path)
    if not path.is_file():
        raise StorageError(f"solution file not found: {path}")
    try:
        with h5py.File(path, "r") as h5:
            _check(h5, path)
            out = {k: h5[k][()] for k in h5 if isinstance(h5[k], h5py.Dataset)}
            out["attrs"] = {k: (v.item() if isinstance(v, np.generic) else v)
                            for k, v in h5.attrs.items()}
            out["names"] = [str(n) for n in h5["q"].attrs.get("names", [])]
            out["joint_names"] = [str(n) for n in h5["u"].attrs.get("names", [])]
            if "solver" in h5:
                out["solver"] = {k: h5["solver"][k][()] for k in h5["solver"]}
    except OSError as exc:
        raise StorageError(f"{path} is not a readable HDF5 file: {exc}") from exc
    prov = out["attrs"].get("provenance")
    if isinstance(prov, str):
        try:
            out["attrs"]["provenance"] = json.loads(prov)
        except json.JSONDecodeError as exc:
            raise StorageError(f"{path}: provenance attr is not JSON") from exc
    return out
