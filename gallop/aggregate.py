"""Tables of the sweep from the solution and benchmark files.

Public names: COT_COLUMNS, solution_row, cot_table, write_tables.
"""

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from gallop.gaits import get_gait
from gallop.metrics import lags
from gallop.storage import atomic_path, read_solution

log = logging.getLogger(__name__)

COT_COLUMNS = ["gait", "style", "flights", "lead", "speed", "success", "solver_status", "cot",
               "stride_period", "duty_factor", "d_f", "d_h", "d_p", "iterations",
               "solve_time_s", "warm_start"]


def solution_row(sol):
    """One row of cot.csv from a solution dict."""
    attrs = sol["attrs"]
    gait = get_gait(attrs["gait"])
    m = lags(sol["footfall"])
    return dict(gait=gait.id, style=gait.style, flights=gait.flights, lead=gait.lead,
                speed=round(float(attrs["speed"]), 2), success=bool(attrs["success"]),
                solver_status=attrs["solver_status"], cot=float(attrs["cot"]),
                stride_period=float(sol["t"][-1] - sol["t"][0]), duty_factor=m["duty_factor"],
                d_f=m["d_f"], d_h=m["d_h"], d_p=m["d_p"], iterations=int(attrs["iterations"]),
                solve_time_s=float(attrs["solve_time_s"]), warm_start=attrs["warm_start"])


def cot_table(paths):
    rows = [solution_row(read_solution(p)) for p in paths]
    table = pd.DataFrame(rows, columns=COT_COLUMNS)
    return table.sort_values(["gait", "speed"]).reset_index(drop=True)


def feasible_ranges(table, verified=None):
    """Per gait: converged points, slowest and fastest converged speed (m/s).

    With `verified` (a verify_table), also the points that converged *and* pass every
    check, and their speed range: a converged point can still fail a check (a
    recorded failure, e.g. the gait class).
    """
    ok = table[table.success]
    out = table.groupby("gait").size().rename("attempted").to_frame()
    out["converged"] = ok.groupby("gait").size()
    out["min_speed"] = ok.groupby("gait").speed.min()
    out["max_speed"] = ok.groupby("gait").speed.max()
    out["min_cot"] = ok.groupby("gait").cot.min()
    counts = {"converged": 0}
    if verified is not None:
        passed = verified[verified.passed][["gait", "speed"]].assign(speed=lambda f: f.speed.round(2))
        good = ok.merge(passed, on=["gait", "speed"])
        out["verified"] = good.groupby("gait").size()
        out["min_speed_verified"] = good.groupby("gait").speed.min()
        out["max_speed_verified"] = good.groupby("gait").speed.max()
        counts["verified"] = 0
    return out.fillna(counts).reset_index()


def benchmark_table(paths):
    """Snakemake benchmark files (one TSV each, path .../{gait}/v{speed}.tsv)."""
    rows = []
    for p in paths:
        p = Path(p)
        bench = pd.read_csv(p, sep="\t")
        bench.insert(0, "speed", float(p.stem[1:]))
        bench.insert(0, "gait", p.parent.name)
        rows.append(bench)
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def _write_csv(frame, path):
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False)


def verify_table(paths):
    """One row per `gallop verify` report (path .../{gait}/v{speed}.txt)."""
    rows = []
    for p in paths:
        p = Path(p)
        lines = p.read_text().splitlines()
        failed = [ln[5:].split(":")[0] for ln in lines if ln.startswith("FAIL ")]
        rows.append(dict(gait=p.parent.name, speed=float(p.stem[1:]), passed=not failed,
                         failed_checks="; ".join(failed)))
    return pd.DataFrame(rows, columns=["gait", "speed", "passed", "failed_checks"])


VALIDATION_COLUMNS = ["gait", "speed", "strides_survived", "strides_run", "fell", "speed_m_s",
                      "cot_optimised", "cot_simulated_mean", "roll_range_deg", "roll_range_optimised_deg",
                      "pitch_range_deg", "pitch_range_optimised_deg", "yaw_range_deg",
                      "yaw_range_optimised_deg", "joint_tracking_rms_rad", "skipped"]


def validation_table(paths):
    """One row per `gallop simulate` report (JSON)."""
    rows = []
    for p in paths:
        r = json.loads(Path(p).read_text())
        row = dict(gait=r["gait"], speed=r["target_speed_m_s"], skipped=r.get("skipped", ""))
        if not row["skipped"]:
            row.update({k: r[k] for k in ("strides_survived", "strides_run", "fell", "speed_m_s",
                                          "cot_optimised", "joint_tracking_rms_rad")})
            row["cot_simulated_mean"] = float(np.mean(r["cot_per_stride"])) if r["cot_per_stride"] else np.nan
            for axis in ("roll", "pitch", "yaw"):
                row[f"{axis}_range_deg"] = r["torso_range_deg"][axis]
                row[f"{axis}_range_optimised_deg"] = r["torso_range_optimised_deg"][axis]
        rows.append(row)
    return pd.DataFrame(rows, columns=VALIDATION_COLUMNS)


def write_tables(solutions, outdir, benchmarks=(), verify=(), validation=()):
    """cot.csv, cot_wide.csv (speed x gait), feasible_range.csv, benchmarks.csv, verify.csv,
    validation.csv (MuJoCo runs)."""
    outdir = Path(outdir)
    table = cot_table(solutions)
    _write_csv(table, outdir / "cot.csv")
    wide = table.assign(cot=np.where(table.success, table.cot, np.nan)).pivot(
        index="speed", columns="gait", values="cot").reset_index()
    _write_csv(wide, outdir / "cot_wide.csv")
    checks = verify_table(verify)
    _write_csv(feasible_ranges(table, checks if verify else None), outdir / "feasible_range.csv")
    _write_csv(benchmark_table(benchmarks), outdir / "benchmarks.csv")
    _write_csv(checks, outdir / "verify.csv")
    _write_csv(validation_table(validation), outdir / "validation.csv")
    log.info("wrote tables of %d solutions to %s", len(table), outdir)
    return table
