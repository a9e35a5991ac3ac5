"""The mesh check over a sweep: points re-solved on a grid twice as fine.

The default grid (10 intervals per single-stance domain, 5 per other) was checked at
2 m/s; it is stretched most far from there (long domains on few intervals at low
speed, short stances at high speed). For a gait, its highest verified speed and one
low speed (`low_speed`, 1 m/s, or the gait's lowest verified speed above it) are
re-solved on the doubled grid, warm from the sweep's point resampled by the
transcription's interpolants (up to `solver.max_iter_regrid` iterations, no restart),
and the CoT change is tabled.

Public names: MESH_COLUMNS, mesh_speeds, mesh_check.
"""

from pathlib import Path

import pandas as pd

MESH_COLUMNS = ["gait", "speed", "grid", "cot", "fine_grid", "fine_cot", "change_percent",
                "fine_status", "fine_verified", "iterations", "solve_time_s"]


def mesh_speeds(speeds, good, low_speed=1.0):
    """(low, high): the first verified speed at or above `low_speed` (or the lowest
    verified one) and the highest verified speed; () when none is verified."""
    ok = [s for s, g in zip(speeds, good) if g]
    if not ok:
        return ()
    low = min((s for s in ok if s >= low_speed - 1e-9), default=min(ok))
    return tuple(sorted({low, max(ok)}))


def mesh_check(config, gait, points, outdir):
    """Re-solve each (speed, path) of `points` on the doubled grid into `outdir`.

    Returns
    -------
    pandas.DataFrame of MESH_COLUMNS, one row per point
    """
    from gallop.config import merge
    from gallop.provenance import provenance
    from gallop.report import verify_report
    from gallop.storage import read_solution
    from gallop.study import solve_point

    # a refinement of the sweep's point, not a new search: no restart from the torque stage,
    # which could leave the point's basin and make the change a change of optimum
    fine = merge(config, {"grid": {k: 2 * v for k, v in config["grid"].items()},
                          "solver": {"warm_torque_restart": False, "warm_retry_restoration": False}})
    rows = []
    for speed, path in points:
        out = Path(outdir) / f"v{speed:.2f}.h5"
        coarse = read_solution(path)["attrs"]
        result = solve_point(fine, gait, speed, out, str(path), provenance(fine))
        _, passed = verify_report(out)
        rows.append(dict(gait=gait.id, speed=speed, grid=str(list(config["grid"].values())),
                         cot=float(coarse["cot"]), fine_grid=str(list(fine["grid"].values())),
                         fine_cot=result.cot,
                         change_percent=100 * (result.cot - coarse["cot"]) / coarse["cot"],
                         fine_status=result.status, fine_verified=bool(result.success and passed),
                         iterations=result.iterations, solve_time_s=result.solve_time_s))
    return pd.DataFrame(rows, columns=MESH_COLUMNS)
