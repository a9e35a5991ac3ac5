"""The `gallop` command line: solve, verify, mirror, simulate, polish, mesh-check, animate,
aggregate, figures, summary.

Exit codes: 0 success; 1 verify found a failing check (or summary --check a stale README);
3 the solver did not converge, or only to points verify rejects (the file is written
with success=false).

Public names: main.
"""

import os

# One thread per solve, set before numpy or casadi load their BLAS: with two OpenBLAS
# threads the same solve was seen to end in different local optima (CoT 0.121 vs
# 0.137, TG2 on the test grid), with one thread it is repeatable.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
# MuJoCo picks its OpenGL backend at its first import: headless EGL (gallop animate)
os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
import logging  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from gallop.errors import GallopError, InputError  # noqa: E402

log = logging.getLogger("gallop")


def _positive_speed(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"speed must be a number, got '{text}'") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"speed must be a positive number of m/s, got {text}")
    return value


def _load_config(path):
    from gallop.config import load_config

    return load_config(path)


def cmd_solve(args):
    from gallop.gaits import get_gait
    from gallop.provenance import provenance
    from gallop.study import solve_point

    config = _load_config(args.config)
    gait = get_gait(args.gait)
    lo, hi = config["speeds"]["search_min"], config["speeds"]["search_max"]
    if not lo <= args.speed <= hi:
        raise InputError(f"speed {args.speed} m/s outside the search range [{lo}, {hi}] of the config")
    result = solve_point(config, gait, args.speed, args.out, args.warm_start, provenance(config))
    print(f"{gait.id} v={args.speed:.2f} m/s {result.status} CoT={result.cot:.4f} "
          f"iterations={result.iterations} time={result.solve_time_s:.1f}s -> {args.out}")
    return 0 if result.success else 3


def cmd_verify(args):
    from gallop.report import verify_report

    text, passed = verify_report(args.file, args.config)
    print(text)
    return 0 if passed else 1


def cmd_mirror(args):
    from gallop.mirror import mirror_solution
    from gallop.storage import read_solution, write_solution

    sol = read_solution(args.file)
    mirrored = mirror_solution(sol, source=str(args.file))
    write_solution(args.out, mirrored, mirrored["names"], mirrored["joint_names"])
    print(f"{sol['attrs']['gait']} -> {mirrored['attrs']['gait']} (mirrored) -> {args.out}")
    return 0


def cmd_simulate(args):
    import json

    from gallop.robot import build_robot
    from gallop.simulate import simulate
    from gallop.storage import atomic_path, read_solution

    config = _load_config(args.config)
    sol = read_solution(args.file)
    base = dict(gait=sol["attrs"]["gait"], target_speed_m_s=float(sol["attrs"]["speed"]),
                solution=str(args.file))
    if not sol["attrs"]["success"]:
        if not args.record_failed:
            raise InputError(f"{args.file} is a failed solve ({sol['attrs']['solver_status']}): "
                             "nothing to simulate")
        with atomic_path(args.out) as tmp:  # the pipeline records it and goes on
            tmp.write_text(json.dumps(dict(base, skipped="failed solve")))
        print(f"{base['gait']} v={base['target_speed_m_s']:.2f} m/s: failed solve, not simulated")
        return 0
    report = dict(simulate(build_robot(config), sol, config), **base)
    with atomic_path(args.out) as tmp:
        tmp.write_text(json.dumps(report, indent=1))
    print(f"{report['gait']} v={report['target_speed_m_s']:.2f} m/s: {report['strides_survived']}"
          f"/{report['strides_run']} strides, speed {report['speed_m_s']:.2f} m/s, CoT per stride "
          f"{', '.join(f'{c:.3f}' for c in report['cot_per_stride'])} (optimised "
          f"{report['cot_optimised']:.3f}) -> {args.out}")
    return 0


def cmd_animate(args):
    from gallop.animate import render_stride, write_gif
    from gallop.robot import build_robot
    from gallop.storage import read_solution

    config = _load_config(args.config)
    sol = read_solution(args.file)
    if not sol["attrs"]["success"]:
        status = sol["attrs"]["solver_status"]
        note = f"{sol['attrs']['gait']} at {sol['attrs']['speed']:.2f} m/s: failed solve ({status})"
        if not args.record_failed:
            raise InputError(f"{args.file} is a failed solve ({status}): nothing to show")
        write_gif(None, args.out, 1.0, note=note)  # the pipeline records it and goes on
        print(f"{note} -> {args.out}")
        return 0
    images = render_stride(build_robot(config), sol, config, frames=args.frames)
    period = float(sol["t"][-1] - sol["t"][0])
    write_gif(images, args.out, period * args.slow_motion)
    print(f"{sol['attrs']['gait']} v={sol['attrs']['speed']:.2f} m/s: {len(images)} frames of one "
          f"{period:.3f} s stride, {args.slow_motion:g}x slower -> {args.out}")
    return 0


def cmd_aggregate(args):
    from gallop.aggregate import write_tables

    speeds = _load_config(args.config)["speeds"]
    write_tables(args.solutions, args.outdir, benchmarks=args.benchmarks, verify=args.verify,
                 validation=args.validation, polish=args.polish, mesh=args.mesh, seed=speeds["seed"],
                 sweep=(speeds["start"], speeds["stop"]))
    return 0


def cmd_summary(args):
    from gallop.config import speed_grid
    from gallop.summary import results_markdown, rewrite_readme

    config = _load_config(args.config)
    for name in ("cot.csv", "verify.csv", "feasible_range.csv", "torso.csv", "benchmarks.csv"):
        if not (args.tables / name).is_file():
            raise InputError(f"{args.tables / name} not found: run `snakemake aggregate` first")
    expected = len(config["gaits"]) * len(speed_grid(config["speeds"]))
    text = results_markdown(args.tables, args.results, expected, config["validation"]["torso_speed"])
    if args.check:
        current = args.readme.read_text()
        if text.rstrip("\n") not in current:
            print(f"{args.readme}'s results block is not what the tables give: run gallop summary")
            return 1
        return 0
    changed = rewrite_readme(args.readme, text)
    print(f"{args.readme}: results block {'rewritten' if changed else 'unchanged'}")
    return 0


def _sweep_of(config, results, gait):
    from gallop.config import speed_grid

    speeds = speed_grid(config["speeds"])
    return speeds, results / "solutions" / gait, results / "verify" / gait


def cmd_polish(args):
    from gallop.gaits import get_gait
    from gallop.polish import polish_gait
    from gallop.provenance import provenance
    from gallop.storage import atomic_path

    config = _load_config(args.config)
    gait = get_gait(args.gait)
    speeds, solutions, reports = _sweep_of(config, args.results, gait.id)
    table = polish_gait(config, gait, speeds, config["speeds"]["seed"], solutions, reports,
                        provenance(config), **config["polish"])
    with atomic_path(args.out) as tmp:
        table.to_csv(tmp, index=False)
    print(f"{gait.id}: {len(table)} re-solves, {int(table.kept.sum())} kept -> {args.out}")
    return 0


def cmd_mesh_check(args):
    from gallop.gaits import get_gait
    from gallop.mesh import mesh_check, mesh_speeds
    from gallop.polish import StoredSweep
    from gallop.storage import atomic_path

    config = _load_config(args.config)
    gait = get_gait(args.gait)
    speeds, solutions, reports = _sweep_of(config, args.results, gait.id)
    sweep = StoredSweep(gait.id, speeds, solutions, reports)
    chosen = mesh_speeds(speeds, sweep.good, config["polish"]["mesh_low_speed"])
    points = [(s, sweep.paths[speeds.index(s)]) for s in chosen]
    table = mesh_check(config, gait, points, args.results / "mesh" / gait.id)
    with atomic_path(args.out) as tmp:
        table.to_csv(tmp, index=False)
    print(table.to_string(index=False))
    return 0


def cmd_figures(args):
    from gallop.figures import write_figures

    config = _load_config(args.config)
    write_figures(args.table, args.solutions, args.outdir, config)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump), exit code 2."""

    def error(self, message):
        self.exit(2, f"gallop: error: {message}\n")


def _parser():
    p = _Parser(prog="gallop", description=__doc__.splitlines()[0])
    p.add_argument("--log-level", default="WARNING")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solve", help="solve one gait at one speed")
    s.add_argument("--gait", required=True)
    s.add_argument("--speed", required=True, type=_positive_speed, help="m/s")
    s.add_argument("--out", required=True, type=Path)
    s.add_argument("--warm-start", type=Path)
    s.add_argument("--config", type=Path)
    s.set_defaults(func=cmd_solve)
    v = sub.add_parser("verify", help="check a solution file with pinocchio")
    v.add_argument("file", type=Path)
    v.add_argument("--config", type=Path, help="override the config stored in the file")
    v.set_defaults(func=cmd_verify)
    m = sub.add_parser("mirror", help="reflect a solution left-right (FR-first <-> FL-first)")
    m.add_argument("file", type=Path)
    m.add_argument("--out", required=True, type=Path)
    m.set_defaults(func=cmd_mirror)
    r = sub.add_parser("simulate", help="run a solution in MuJoCo under the QP tracking controller")
    r.add_argument("file", type=Path)
    r.add_argument("--out", required=True, type=Path, help="JSON report")
    r.add_argument("--config", type=Path)
    r.add_argument("--record-failed", action="store_true",
                   help="for a failed solve, write a 'skipped' report instead of an error")
    r.set_defaults(func=cmd_simulate)
    n = sub.add_parser("animate", help="GIF of one optimised stride, rendered headless by MuJoCo")
    n.add_argument("file", type=Path)
    n.add_argument("--out", required=True, type=Path, help="GIF")
    n.add_argument("--config", type=Path)
    n.add_argument("--frames", type=int, default=48)
    n.add_argument("--slow-motion", type=float, default=5.0, help="playback this many times slower")
    n.add_argument("--record-failed", action="store_true",
                   help="for a failed solve, a one-frame GIF that says so instead of an error")
    n.set_defaults(func=cmd_animate)
    a = sub.add_parser("aggregate", help="tables from solution files")
    a.add_argument("solutions", nargs="*", type=Path)
    a.add_argument("--benchmarks", nargs="*", type=Path, default=[])
    a.add_argument("--verify", nargs="*", type=Path, default=[], help="gallop verify reports")
    a.add_argument("--validation", nargs="*", type=Path, default=[], help="gallop simulate reports")
    a.add_argument("--polish", nargs="*", type=Path, default=[], help="gallop polish tables")
    a.add_argument("--mesh", nargs="*", type=Path, default=[], help="gallop mesh-check tables")
    a.add_argument("--outdir", required=True, type=Path)
    a.add_argument("--config", type=Path, help="the run's config (its seed speed and sweep range)")
    a.set_defaults(func=cmd_aggregate)
    y = sub.add_parser("summary", help="rewrite the README's results block from the tables")
    y.add_argument("--tables", type=Path, default=Path("results/tables"))
    y.add_argument("--results", type=Path, default=Path("results"))
    y.add_argument("--readme", type=Path, default=Path("README.md"))
    y.add_argument("--config", type=Path, help="the run's config (gaits, speeds, torso speed)")
    y.add_argument("--check", action="store_true", help="exit 1 if the block is not up to date")
    y.set_defaults(func=cmd_summary)
    after_chains = (("polish", cmd_polish, "after a gait's chains: basin jumps and chain ends re-solved"),
                    ("mesh-check", cmd_mesh_check, "a gait's highest and a low speed on the doubled grid"))
    for name, func, doc in after_chains:
        c = sub.add_parser(name, help=doc)
        c.add_argument("--gait", required=True)
        c.add_argument("--config", type=Path, help="the run's config (speeds, solve sections, polish)")
        c.add_argument("--results", type=Path, default=Path("results"), help="the sweep's results directory")
        c.add_argument("--out", required=True, type=Path, help="CSV, a row per re-solve")
        c.set_defaults(func=func)
    f = sub.add_parser("figures", help="figures from the CoT table and solution files")
    f.add_argument("--table", required=True, type=Path)
    f.add_argument("solutions", nargs="*", type=Path)
    f.add_argument("--outdir", required=True, type=Path)
    f.add_argument("--config", type=Path)
    f.set_defaults(func=cmd_figures)
    return p


def main(argv=None):
    args = _parser().parse_args(argv)
    logging.basicConfig(level=args.log_level.upper(), format="%(asctime)s %(name)s %(message)s")
    try:
        return args.func(args)
    except GallopError as exc:
        print(f"gallop: error: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":
    sys.exit(main())
