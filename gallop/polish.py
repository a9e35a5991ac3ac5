"""After a gait's chains: points left in a worse basin, and chain ends tried again.

A basin jump is a verified point whose CoT stands more than `threshold` (2%) above the
line through its verified neighbours: a warm step converged, verified, in a worse local
optimum. Each is re-solved warm from each neighbour in turn (its chain came from one
side only) and the lowest verified result is kept; rounds repeat until no point moves.

A chain end is tried again when no limit binds at its last verified point that did not
already bind at the seed (gallop.limits): many limits bind at every optimum, so a limit
binding at the end explains it only if it is new there. The retry is a cold solve at
the first failed speed from generated guesses; from a verified result the chain goes
on outward, warm, until a step fails.

A better point replaces the sweep's file in place (atomically), with its verify report;
each attempt is a row of the returned table (results/polish/{gait}.csv).

Public names: POLISH_COLUMNS, StoredSweep, basin_jumps, polish_gait.
"""

import logging
import os
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

log = logging.getLogger(__name__)

POLISH_COLUMNS = ["gait", "speed", "kind", "round", "start", "status", "cot_before", "cot_after",
                  "kept", "iterations", "solve_time_s"]


def basin_jumps(speeds, cot, good, gap_max, threshold=0.02):
    """Indices of good points whose CoT exceeds (1 + threshold) times the line through
    the nearest good point on each side, both within `gap_max` (m/s)."""
    idx = [i for i in range(len(speeds)) if good[i]]
    out = []
    for left, mid, right in zip(idx, idx[1:], idx[2:]):
        s0, s1, s2 = speeds[left], speeds[mid], speeds[right]
        if s1 - s0 > gap_max + 1e-9 or s2 - s1 > gap_max + 1e-9:
            continue
        line = cot[left] + (cot[right] - cot[left]) * (s1 - s0) / (s2 - s0)
        if cot[mid] > (1 + threshold) * line:
            out.append(mid)
    return out


class StoredSweep:
    """A gait's stored points: paths, status, CoT, verify verdict."""

    def __init__(self, gait, speeds, solutions, reports):
        self.gait, self.speeds = gait, list(speeds)
        self.paths = [Path(solutions) / f"v{s:.2f}.h5" for s in self.speeds]
        self.reports = [Path(reports) / f"v{s:.2f}.txt" for s in self.speeds]
        self.reload()

    def reload(self):
        from gallop.storage import read_solution

        self.cot, self.good = [], []
        for path, report in zip(self.paths, self.reports):
            attrs = read_solution(path)["attrs"]
            passed = report.is_file() and report.read_text().strip().splitlines()[-1].startswith("PASS")
            self.cot.append(float(attrs["cot"]))
            self.good.append(bool(attrs["success"]) and passed)


def _attempt(config, gait, speed, start, provenance, workdir):
    """solve_point into a temporary file: (result, path)."""
    from gallop.study import solve_point

    fd, tmp = tempfile.mkstemp(suffix=".h5", dir=workdir)
    os.close(fd)
    result = solve_point(config, gait, speed, tmp, None if start == "cold" else str(start), provenance)
    return result, Path(tmp)


def _keep(sweep, i, tmp):
    """The attempt at `tmp` becomes point i of the sweep, with its verify report."""
    from gallop.report import verify_report
    from gallop.storage import atomic_path

    text, _ = verify_report(tmp)
    os.replace(tmp, sweep.paths[i])
    with atomic_path(sweep.reports[i]) as report:
        report.write_text(text.replace(str(tmp), str(sweep.paths[i])) + "\n")
    sweep.reload()


def _row(sweep, i, kind, rnd, start, result, before, kept):
    return dict(gait=sweep.gait, speed=sweep.speeds[i], kind=kind, round=rnd, start=str(start),
                status=result.status, cot_before=before, cot_after=result.cot, kept=kept,
                iterations=result.iterations, solve_time_s=result.solve_time_s)


def _try(config, gait, sweep, i, start, provenance, workdir, rows, kind, rnd, better):
    """Solve point i from `start`; keep it when verified and `better(result)`."""
    before = sweep.cot[i] if sweep.good[i] else np.nan
    result, tmp = _attempt(config, gait, sweep.speeds[i], start, provenance, workdir)
    kept = bool(result.success and better(result))
    if kept:
        _keep(sweep, i, tmp)
    else:
        tmp.unlink(missing_ok=True)
    rows.append(_row(sweep, i, kind, rnd, start, result, before, kept))
    log.info("%s %.2f m/s %s from %s: %s, CoT %.4f%s", gait.id, sweep.speeds[i], kind, start,
             result.status, result.cot, " (kept)" if kept else "")
    return kept


def _polish_jumps(config, gait, sweep, provenance, workdir, rows, threshold, rounds):
    gap = config["solver"]["warm_gap_max"]
    for rnd in range(1, rounds + 1):
        jumps = basin_jumps(sweep.speeds, sweep.cot, sweep.good, gap, threshold)
        moved = False
        for i in jumps:
            left = max(j for j in range(i) if sweep.good[j])
            right = min(j for j in range(i + 1, len(sweep.speeds)) if sweep.good[j])
            for j in (left, right):
                moved |= _try(config, gait, sweep, i, sweep.paths[j], provenance, workdir, rows,
                              "basin jump", rnd, lambda r, i=i: r.cot < sweep.cot[i])
        if not moved:
            return


def _new_limit_at_end(config, sweep, i, seed):
    """Whether a limit binds at point i that does not bind at the seed point."""
    from gallop.limits import binding, limit_reach
    from gallop.robot import build_robot
    from gallop.storage import read_solution

    robot = build_robot(config)
    reach = [limit_reach(read_solution(sweep.paths[k]), config, robot) for k in (i, seed)]
    return bool(set(binding(reach[0])) - set(binding(reach[1])))


def _retry_ends(config, gait, sweep, seed_speed, provenance, workdir, rows):
    seed = sweep.speeds.index(seed_speed)
    if not sweep.good[seed]:
        return
    for step in (1, -1):
        chain = range(seed, len(sweep.speeds)) if step == 1 else range(seed, -1, -1)
        good = [i for i in chain if sweep.good[i]]
        last = good[-1]
        first = last + step
        if not 0 <= first < len(sweep.speeds) or _new_limit_at_end(config, sweep, last, seed):
            continue
        i, start = first, "cold"
        while 0 <= i < len(sweep.speeds) and not sweep.good[i]:
            if not _try(config, gait, sweep, i, start, provenance, workdir, rows, "chain end", 0,
                        lambda r: True):
                break
            i, start = i + step, sweep.paths[i]


def polish_gait(config, gait, speeds, seed_speed, solutions, reports, provenance,
                basin_threshold=0.02, rounds=5, retry_chain_ends=True, mesh_low_speed=None):
    """Retry the chain ends, then re-solve the basin jumps of one gait's sweep, in place.

    Parameters
    ----------
    config : the solve config; gait : gallop.gaits.Gait
    speeds : the sweep's speeds (m/s), ascending; seed_speed : the cold seed's
    solutions, reports : directories of the gait's solution files and verify reports
    provenance : the provenance record of the re-solves (gallop.provenance.provenance)
    basin_threshold, rounds, retry_chain_ends : config.yaml's `polish` (mesh_low_speed is
        the mesh check's, accepted so that the section can be passed whole)

    Returns
    -------
    pandas.DataFrame of POLISH_COLUMNS, one row per attempt
    """
    sweep = StoredSweep(gait.id, speeds, solutions, reports)
    rows = []
    with tempfile.TemporaryDirectory(dir=solutions, prefix=".polish-") as workdir:
        if retry_chain_ends:
            _retry_ends(config, gait, sweep, seed_speed, provenance, workdir, rows)
        _polish_jumps(config, gait, sweep, provenance, workdir, rows, basin_threshold, rounds)
    return pd.DataFrame(rows, columns=POLISH_COLUMNS)
