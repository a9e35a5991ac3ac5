"""Tables of the sweep from the solution and benchmark files.

Public names: COT_COLUMNS, CHAIN_COLUMNS, solution_row, cot_table, limits_table,
feasible_ranges, torso_table, write_tables.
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
               "solve_time_s", "warm_start", "solver_version"]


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
                solve_time_s=float(attrs["solve_time_s"]), warm_start=attrs["warm_start"],
                solver_version=(attrs.get("provenance") or {}).get("solver_version"))


def cot_table(paths):
    rows = [solution_row(read_solution(p)) for p in paths]
    table = pd.DataFrame(rows, columns=COT_COLUMNS)
    return table.sort_values(["gait", "speed"]).reset_index(drop=True)


def limits_table(paths, table):
    """One row per converged point: the reach of every limit family (gallop.limits),
    under the config of the file's own provenance."""
    from gallop.config import load_config, merge
    from gallop.limits import limit_reach
    from gallop.provenance import solve_config_hash
    from gallop.robot import build_robot

    ok = set(zip(table.gait[table.success], table.speed[table.success]))
    base, robots, rows = load_config(), {}, []
    for p in paths:
        sol = read_solution(p)
        key = (sol["attrs"]["gait"], round(float(sol["attrs"]["speed"]), 2))
        if key not in ok:
            continue
        config = merge(base, sol["attrs"]["provenance"].get("config", {}))
        digest = solve_config_hash(config)
        if digest not in robots:
            robots[digest] = build_robot(config)
        rows.append(dict(gait=key[0], speed=key[1], **limit_reach(sol, config, robots[digest])))
    return pd.DataFrame(rows).sort_values(["gait", "speed"]).reset_index(drop=True) if rows else \
        pd.DataFrame(columns=["gait", "speed"])


def torso_table(paths, table):
    """Peak-to-peak roll, pitch and yaw (deg) of the torso over the stride, per converged point."""
    from gallop.metrics import torso_ranges

    ok = set(zip(table.gait[table.success], table.speed[table.success]))
    rows = []
    for p in paths:
        sol = read_solution(p)
        key = (sol["attrs"]["gait"], round(float(sol["attrs"]["speed"]), 2))
        if key in ok:
            ranges = torso_ranges(sol["q"])
            rows.append(dict(gait=key[0], speed=key[1], **{f"{k}_range_deg": ranges[k]
                                                        for k in ("roll", "pitch", "yaw")}))
    columns = ["gait", "speed", "roll_range_deg", "pitch_range_deg", "yaw_range_deg"]
    return pd.DataFrame(rows, columns=columns).sort_values(["gait", "speed"]).reset_index(drop=True)


CHAIN_COLUMNS = ["gait", "direction", "attempted", "converged", "verified", "last_speed", "last_cot",
                 "first_failed_speed", "first_failed_status", "end", "binding", "binding_not_at_seed"]


def _reach_of(limits, gait, speed):
    row = limits[(limits.gait == gait) & np.isclose(limits.speed, speed)]
    return {} if row.empty else row.drop(columns=["gait", "speed"]).iloc[0].to_dict()


def _chain_end(chain, limits, seed_speed):
    """(end, binding, binding_not_at_seed) of a chain's last good point."""
    from gallop.limits import PHYSICAL, SOLVER_BOXES, binding

    last = chain[chain.good].iloc[-1]
    bound = binding(_reach_of(limits, last.gait, last.speed))
    at_seed = set(binding(_reach_of(limits, last.gait, seed_speed)))
    if any(name in PHYSICAL for name in bound):
        end = "physical limit"
    elif any(name in SOLVER_BOXES for name in bound):
        end = "solver box"
    else:
        end = "solver failure"
    return end, "; ".join(bound), "; ".join(n for n in bound if n not in at_seed)


def feasible_ranges(table, verified=None, limits=None, seed=2.0, sweep=None):
    """Per gait and direction from the seed speed (up, down): the chain's points, its
    last good speed (converged, and passing verify when `verified` is given), the first
    failed speed past it and that solve's status, and why the chain ended there.

    `end`: "end of sweep" (the chain reached `sweep`'s bound, (lo, hi) m/s), "not yet
    solved" or "not yet verified" (no file past the last good one, or the next one
    converged without a verify report yet: a sweep still running), "physical
    limit" (a robot or study limit binds at the last good point: gallop.limits),
    "solver box" (only a solver box binds), "solver failure" (none binds), "seed failed".
    `binding` lists the binding limits at the last good point, nearest first;
    `binding_not_at_seed` those of them that do not bind at the seed speed.
    """
    table = table.assign(speed=table.speed.round(2))
    good, unchecked = table.success.copy(), pd.Series(False, index=table.index)
    if verified is not None:
        points = pd.MultiIndex.from_frame(table[["gait", "speed"]])
        checks = verified.assign(speed=lambda f: f.speed.round(2))
        good &= points.isin(pd.MultiIndex.from_frame(checks[checks.passed][["gait", "speed"]]))
        # converged, its verify report not written yet: a sweep still running
        unchecked = table.success & ~points.isin(pd.MultiIndex.from_frame(checks[["gait", "speed"]]))
    table = table.assign(good=good.to_numpy(), unchecked=unchecked.to_numpy())
    limits = limits if limits is not None else pd.DataFrame(columns=["gait", "speed"])
    lo, hi = sweep or (table.speed.min(), table.speed.max())
    rows = []
    for gait, points in table.groupby("gait"):
        up = points[points.speed >= seed].sort_values("speed")
        down = points[points.speed <= seed].sort_values("speed", ascending=False)
        for direction, chain in (("up", up), ("down", down)):
            row = dict(gait=gait, direction=direction, attempted=len(chain),
                       converged=int(chain.success.sum()), verified=int(chain.good.sum()))
            if chain.empty or not chain.good.iloc[0]:
                rows.append(dict(row, end="seed failed"))
                continue
            last = chain[chain.good].iloc[-1]
            after = chain[(chain.speed - last.speed) * (1 if direction == "up" else -1) > 0]
            row.update(last_speed=last.speed, last_cot=last.cot)
            if np.isclose(last.speed, hi if direction == "up" else lo):
                row["end"] = "end of sweep"
            elif after.empty:  # a sweep still running
                row["end"] = "not yet solved"
            elif after.iloc[0].unchecked:
                row["end"] = "not yet verified"
            else:
                row["end"], row["binding"], row["binding_not_at_seed"] = _chain_end(chain, limits, seed)
            if not after.empty:
                first = after[~after.good].iloc[0] if (~after.good).any() else after.iloc[0]
                row.update(first_failed_speed=first.speed, first_failed_status=first.solver_status)
            rows.append(row)
    return pd.DataFrame(rows, columns=CHAIN_COLUMNS)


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
                      "yaw_range_optimised_deg", "joint_tracking_rms_rad", "peak_torque_hip",
                      "peak_torque_thigh", "peak_torque_calf", "skipped"]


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
            for kind, share in r.get("peak_torque_of_limit", {}).items():
                row[f"peak_torque_{kind}"] = share
            for axis in ("roll", "pitch", "yaw"):
                row[f"{axis}_range_deg"] = r["torso_range_deg"][axis]
                row[f"{axis}_range_optimised_deg"] = r["torso_range_optimised_deg"][axis]
        rows.append(row)
    return pd.DataFrame(rows, columns=VALIDATION_COLUMNS)


def _concat(paths, columns):
    frames = [pd.read_csv(p) for p in paths]
    frames = [f for f in frames if not f.empty]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=columns)


def write_tables(solutions, outdir, benchmarks=(), verify=(), validation=(), polish=(), mesh=(),
                 seed=2.0, sweep=None):
    """cot.csv, cot_wide.csv (speed x gait), limits.csv, torso.csv, feasible_range.csv (chains from
    the `seed` speed, m/s, over the sweep's (lo, hi) bounds), benchmarks.csv, verify.csv,
    validation.csv (MuJoCo runs), polish.csv and mesh_check.csv (the gallop polish and
    gallop mesh-check tables of every gait)."""
    from gallop.mesh import MESH_COLUMNS
    from gallop.polish import POLISH_COLUMNS

    outdir = Path(outdir)
    table = cot_table(solutions)
    _write_csv(table, outdir / "cot.csv")
    wide = table.assign(cot=np.where(table.success, table.cot, np.nan)).pivot(
        index="speed", columns="gait", values="cot").reset_index()
    _write_csv(wide, outdir / "cot_wide.csv")
    checks = verify_table(verify)
    limits = limits_table(solutions, table)
    _write_csv(limits, outdir / "limits.csv")
    _write_csv(torso_table(solutions, table), outdir / "torso.csv")
    _write_csv(feasible_ranges(table, checks if verify else None, limits, seed, sweep),
               outdir / "feasible_range.csv")
    _write_csv(benchmark_table(benchmarks), outdir / "benchmarks.csv")
    _write_csv(checks, outdir / "verify.csv")
    _write_csv(validation_table(validation), outdir / "validation.csv")
    _write_csv(_concat(polish, POLISH_COLUMNS), outdir / "polish.csv")
    _write_csv(_concat(mesh, MESH_COLUMNS), outdir / "mesh_check.csv")
    log.info("wrote tables of %d solutions to %s", len(table), outdir)
    return table
