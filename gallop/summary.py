"""The README's results section, written from the committed tables (never by hand).

`gallop summary` replaces the text between START and END in README.md with
`results_markdown`: how much of the sweep is done, the CoT figure, each gait's
feasible range and why its chains end, the cheapest gait per speed band, the torso's
ranges at the torso speed, the size of the committed results and the compute spent.

Public names: START, END, results_markdown, rewrite_readme.
"""

from pathlib import Path

import numpy as np
import pandas as pd

from gallop.errors import InputError

START = "<!-- results: written by `gallop summary` from results/tables; do not edit -->"
END = "<!-- end of results -->"


def _good(tables):
    """cot.csv with a `good` column: converged and passing every verify check."""
    cot = pd.read_csv(tables / "cot.csv")
    checks = pd.read_csv(tables / "verify.csv")
    passed = set(zip(checks.gait[checks.passed], checks.speed[checks.passed].round(2)))
    return cot.assign(good=[bool(s) and (g, round(v, 2)) in passed
                            for g, v, s in zip(cot.gait, cot.speed, cot.success)])


def _progress(cot, expected):
    versions = sorted(v for v in cot.solver_version.dropna().unique())
    return (f"{len(cot)} of {expected} points solved: {int(cot.success.sum())} converged, "
            f"{int(cot.good.sum())} pass `verify`, {int((~cot.success).sum())} recorded as "
            f"failed with their solver status; solver version {', '.join(versions) or 'none'}.")


def _end(row, direction):
    if pd.isna(row.get(f"{direction}_last")):
        return row[f"{direction}_end"]
    text = f"{row[f'{direction}_last']:.1f}: {row[f'{direction}_end']}"
    if not pd.isna(row.get(f"{direction}_failed")):
        text += f" (next {row[f'{direction}_failed']:.1f}: {row[f'{direction}_status']})"
    return text


def _feasible(tables, cot):
    chains = pd.read_csv(tables / "feasible_range.csv")
    lines = ["| gait | verified range (m/s) | lowest CoT (at m/s) | chain down ends at | chain up ends at |",
             "|---|---|---|---|---|"]
    for gait, rows in chains.groupby("gait"):
        row = {}
        for _, chain in rows.iterrows():
            d = chain.direction
            row.update({f"{d}_last": chain.last_speed, f"{d}_end": chain.end,
                        f"{d}_failed": chain.first_failed_speed, f"{d}_status": chain.first_failed_status})
        good = cot[(cot.gait == gait) & cot.good]
        span = f"{good.speed.min():.1f} to {good.speed.max():.1f}" if len(good) else "none"
        best = good.loc[good.cot.idxmin()] if len(good) else None
        low = f"{best.cot:.4f} ({best.speed:.1f})" if best is not None else "-"
        lines.append(f"| {gait} | {span} | {low} | {_end(row, 'down')} | {_end(row, 'up')} |")
    return lines


def _cheapest(cot):
    """Speed bands over which one gait has the lowest verified CoT."""
    wide = cot[cot.good].pivot_table(index="speed", columns="gait", values="cot")
    if wide.empty:
        return ["No speed has a verified point yet."]
    best = wide.idxmin(axis=1)
    lines = ["| speeds (m/s) | cheapest gait | its CoT | runner-up (median margin) | gaits compared |",
             "|---|---|---|---|---|"]
    band = (best != best.shift()).cumsum()
    for _, speeds in best.groupby(band):
        gait = speeds.iloc[0]
        rows = wide.loc[speeds.index]
        cots = rows[gait]
        others = rows.drop(columns=gait).dropna(how="all")
        if others.empty:
            runner_text = "-"
        else:
            margin = ((others.min(axis=1) - cots[others.index]) / cots[others.index] * 100).median()
            runner_text = f"{others.idxmin(axis=1).mode().iloc[0]} (+{margin:.1f}%)"
        counts = rows.notna().sum(axis=1)
        n = f"{counts.min()}" if counts.min() == counts.max() else f"{counts.min()} to {counts.max()}"
        lines.append(f"| {speeds.index[0]:.1f} to {speeds.index[-1]:.1f} | {gait} | "
                     f"{cots.min():.4f} to {cots.max():.4f} | {runner_text} | {n} |")
    return lines


def _torso(tables, cot, torso_speed):
    torso = pd.read_csv(tables / "torso.csv")
    good = set(zip(cot.gait[cot.good], cot.speed[cot.good].round(2)))
    torso = torso[[(g, round(s, 2)) in good for g, s in zip(torso.gait, torso.speed)]]
    gaits = sorted(cot.gait.unique())
    common = [s for s, rows in torso.groupby("speed") if set(rows.gait) == set(gaits)]
    if not common:
        return None, ["No speed has a verified point of every gait yet."]
    speed = torso_speed if any(np.isclose(common, torso_speed)) else \
        max(s for s in common if s <= torso_speed) if min(common) <= torso_speed else min(common)
    rows = torso[np.isclose(torso.speed, speed)].set_index("gait")
    lines = ["| gait | roll (deg) | pitch (deg) | yaw (deg) |", "|---|---|---|---|"]
    for gait in gaits:
        r = rows.loc[gait]
        lines.append(f"| {gait} | {r.roll_range_deg:.1f} | {r.pitch_range_deg:.1f} | {r.yaw_range_deg:.1f} |")
    return speed, lines


def _after_chains(tables):
    """The polish and mesh-check lines (nothing when neither has run)."""
    lines = []
    polish = pd.read_csv(tables / "polish.csv") if (tables / "polish.csv").is_file() else pd.DataFrame()
    if not polish.empty:
        kept = polish[polish.kept]
        jumps = kept[kept.kind == "basin jump"]
        change = (100 * (jumps.cot_after - jumps.cot_before) / jumps.cot_before).median()
        moved = f"{len(jumps)} basin jumps" + (f", median CoT change {change:.1f}%" if len(jumps) else "")
        lines += ["", f"After the chains (`results/tables/polish.csv`): {len(polish)} re-solves, "
                  f"{len(kept)} kept ({moved}; {int((kept.kind == 'chain end').sum())} chain-end points)."]
    mesh = pd.read_csv(tables / "mesh_check.csv") if (tables / "mesh_check.csv").is_file() else pd.DataFrame()
    if not mesh.empty:
        ok = mesh[mesh.fine_verified]
        miss = mesh[~mesh.fine_verified | (mesh.change_percent.abs() >= 3.0)]
        where = ", ".join(f"{r.gait} {r.speed:.1f} ({r.change_percent:+.1f}%"
                          f"{'' if r.fine_verified else ', not verified'})" for r in miss.itertuples())
        lines += ["", f"Mesh check on the doubled grid (`results/tables/mesh_check.csv`): {len(mesh)} points, "
                  f"{len(ok)} verified, CoT change {ok.change_percent.min():+.1f}% to "
                  f"{ok.change_percent.max():+.1f}%" + (f"; not resolved within 3%: {where}." if len(miss) else
                                                         "; every point within 3%.")]
    return lines


def _size(results):
    """(files, MB) of `results` as committed: the files git tracks there (a running
    sweep's newer files are not counted until they are added), else all of them."""
    import subprocess

    results = Path(results)
    try:
        listed = subprocess.run(["git", "ls-files", "-z", "."], cwd=results, capture_output=True,
                                text=True, check=True).stdout.split("\0")
        files = [results / name for name in listed if name and (results / name).is_file()]
    except (OSError, subprocess.CalledProcessError):
        files = [p for p in results.rglob("*") if p.is_file()]
    return len(files), sum(p.stat().st_size for p in files) / 1e6


def _compute(tables, cot):
    bench = pd.read_csv(tables / "benchmarks.csv")
    if bench.empty:
        return "No benchmark file yet."
    seconds, cpu = bench.s.sum(), bench.cpu_time.sum()
    per_hour = len(bench) / (seconds / 3600)
    # on enough CPUs the chains run side by side: the longest chain (seed included) bounds it
    seed = cot[cot.warm_start == "cold"][["gait", "speed"]]
    chain = []
    for gait, rows in bench.groupby("gait"):
        s0 = seed[seed.gait == gait].speed
        s0 = float(s0.iloc[0]) if len(s0) else 2.0
        base = rows[np.isclose(rows.speed, s0)].s.sum()
        chain += [base + rows[rows.speed > s0 + 1e-9].s.sum(), base + rows[rows.speed < s0 - 1e-9].s.sum()]
    return (f"{len(bench)} solve jobs took {seconds / 3600:.1f} job hours of wall time and "
            f"{cpu / 3600:.1f} CPU hours (Snakemake `benchmark:` files, summed; other jobs shared "
            f"the cores): {per_hour:.1f} points per job hour, so these points take about "
            f"{seconds / 3600 / 2:.1f} h on 2 cores kept busy, and on 16 or more Slurm CPUs about "
            f"{max(chain) / 3600:.1f} h, the longest chain's (16 chains run side by side).")


def results_markdown(tables, results, expected, torso_speed):
    """The README's results section from the tables in `tables` (results/tables)."""
    tables = Path(tables)
    cot = _good(tables)
    speed, torso = _torso(tables, cot, torso_speed)
    n, mb = _size(results)
    out = [START, "", _progress(cot, expected), "",
           "![CoT against speed, every gait](results/figures/cot_vs_speed.png)", "",
           "Feasible ranges (`results/tables/feasible_range.csv`; why each chain ends: "
           "the limits that bind at its last point are listed there):", ""]
    out += _feasible(tables, cot) + ["", "Cheapest gait per speed band (verified points only):", ""]
    out += _cheapest(cot)
    title = f"Torso ranges at {speed:.1f} m/s" if speed is not None else "Torso ranges"
    out += ["", f"{title}, peak to peak over a stride (`results/tables/torso.csv`):", ""] + torso
    out += _after_chains(tables)
    out += ["", f"The committed results: {n} files, {mb:.1f} MB. {_compute(tables, cot)}", "", END]
    return "\n".join(out) + "\n"


def rewrite_readme(readme, text):
    """Replace the START..END block of `readme` with `text`; True if it changed."""
    readme = Path(readme)
    old = readme.read_text()
    if START not in old or END not in old:
        raise InputError(f"{readme} has no results block to rewrite ({START} ... {END})")
    head, rest = old.split(START, 1)
    tail = rest.split(END, 1)[1]
    new = head + text.rstrip("\n") + tail
    if new != old:
        readme.write_text(new)
    return new != old
