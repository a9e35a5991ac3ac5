"""Solve benchmark: NLP size, cold and warm solve time and iterations per gait;
with --refine, the CoT change on a grid twice as fine (warm-started); and the cost
of the dynamics Jacobian per node next to pinocchio's computeRNEADerivatives (the
whole node function against RNEA plus foot kinematics derivatives, and the dynamics
residual alone against RNEA with the feet's forces as external forces).

    python benchmarks/solve.py [--config FILE] [--gaits TG2 RG2 ...] [--refine] [--out DIR]
    python benchmarks/solve.py --table [--out DIR]      # the table of what has been run
    python benchmarks/solve.py --from-sweep results/solutions --out results/benchmark-sweep

Each gait's solutions go under --out/{gait}/ (default results/benchmark) with its
measurements in benchmark.json, so gaits can be run in separate processes (one thread
each) and a gait already measured is skipped unless --force (with --refine, only its
refinement is added). Every file is verified. With --from-sweep the cold and warm
rows are read from a sweep's own files at 2.0, 2.1 and 1.9 m/s (the same solves, as
the sweep ran them, two at a time on the 2 cores) instead of solved again, on every
run; --refine then starts from the sweep's 2.0 m/s file, and a refinement already
measured from the same seed is kept.
"""

import argparse
import json
import statistics
import time
from pathlib import Path

import gallop.cli  # noqa: F401,E402  (pins BLAS to one thread before numpy loads, as for solves)
import numpy as np


def _per_call(fn, n=2000, repeats=7):
    """Seconds per call of fn: the best of `repeats` runs of n calls (as timeit does:
    on a shared machine the other runs measure the other processes)."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - start) / n)
    return best


def jacobian_cost(config, nodes=1000):
    """Seconds per node of the node Jacobian and of pinocchio's derivatives, same state.

    Ours: the compiled Jacobian of the node function (dynamics residual, foot
    acceleration, position, velocity: 54 x 78), once per Python call and mapped over
    `nodes` nodes in one call (how the NLP evaluates it). Pinocchio's:
    computeRNEADerivatives alone, and with the foot kinematics derivatives it lacks
    (computeForwardKinematicsDerivatives, then per foot getFrameAccelerationDerivatives,
    which gives the velocity derivatives too, and getFrameJacobian).
    """
    import pinocchio as pin

    from gallop.compiled import node_functions
    from gallop.config import REPO_ROOT
    from gallop.dynamics import build_dynamics
    from gallop.robot import build_robot

    robot = build_robot(config)
    funcs = node_functions(robot, build_dynamics(robot), True, REPO_ROOT / config["solver"]["cache_dir"])
    jac = funcs.node.jacobian()
    rng = np.random.default_rng(0)
    z = rng.uniform(-1, 1, (78, nodes))
    out = np.zeros(54)
    single = _per_call(lambda: jac(z[:, 0], out))
    mapped_fn, outs = jac.map(nodes), np.zeros((54, nodes))
    mapped = _per_call(lambda: mapped_fn(z, outs), n=5) / nodes
    model, data = robot.model, robot.model.createData()
    q, v, a = z[:18, 0], z[18:36, 0], z[36:54, 0]
    rnea = _per_call(lambda: pin.computeRNEADerivatives(model, data, q, v, a))
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def with_feet():
        pin.computeRNEADerivatives(model, data, q, v, a)
        pin.computeForwardKinematicsDerivatives(model, data, q, v, a)
        for fid in robot.foot_frame_ids.values():
            pin.getFrameAccelerationDerivatives(model, data, fid, lwa)
            pin.getFrameJacobian(model, data, fid, lwa)

    return dict(single=single, mapped=mapped, rnea=rnea, rnea_feet=_per_call(with_feet),
                **residual_jacobian_cost(robot, z, fext_joints=[
                    model.frames[fid].parentJoint for fid in robot.foot_frame_ids.values()]))


def residual_jacobian_cost(robot, z, fext_joints):
    """Seconds per node of the dynamics constraint's Jacobian alone (the residual
    M a + h - S^T u - sum J_i^T f_i: 18 x 78, mapped), as the NLP evaluates it
    (gallop.rnea_derivatives, compiled like the node function) and by CasADi's AD of
    the recursion, and of computeRNEADerivatives with the feet's forces as external
    forces (fext at the calf joints): the same quantity's derivatives, the same state."""
    import tempfile

    import casadi as ca
    import pinocchio as pin

    from gallop.compiled import NODE_OUT, _symbolic, compile_library, residual_jacobian_function
    from gallop.dynamics import build_dynamics

    node = _symbolic(build_dynamics(robot))[0]
    sym = ca.SX.sym("z", 78)
    ad = ca.Function("gallop_residual", [sym], [node(sym)[NODE_OUT["residual"]]]).jacobian()
    nodes, cost = z.shape[1], {}
    with tempfile.TemporaryDirectory() as tmp:
        for key, fun in (("residual", residual_jacobian_function(robot)), ("residual_ad", ad)):
            library = Path(tmp) / f"{fun.name()}.so"
            compile_library([fun], library)
            jac = ca.external(fun.name(), str(library))
            ins = [z] + [np.zeros((18, nodes))] * (jac.n_in() - 1)  # AD's takes the outputs too
            mapped_fn = jac.map(nodes)
            cost[key] = _per_call(lambda: mapped_fn(*ins), n=5) / nodes
    model, data = robot.model, robot.model.createData()
    q, v, a = z[:18, 0], z[18:36, 0], z[36:54, 0]
    fext = pin.StdVec_Force()
    for j in range(model.njoints):
        fext.append(pin.Force(np.r_[z[66:69, 0], np.zeros(3)]) if j in fext_joints else pin.Force.Zero())
    cost["rnea_fext"] = _per_call(lambda: pin.computeRNEADerivatives(model, data, q, v, a, fext))
    return cost


def _measure(path, config):
    """Time, iterations, status, CoT and stages of a written solve, and its verify verdict.

    The file holds what the solve returned (gallop.study.solution_record), so a
    benchmark solve and a sweep's file are measured alike.
    """
    from gallop.storage import read_solution
    from gallop.verify import verify_solution

    sol = read_solution(path)
    attrs = sol["attrs"]
    checks, _ = verify_solution(sol, config)
    return {"s": round(float(attrs["solve_time_s"]), 1), "it": int(attrs["iterations"]),
            "status": str(attrs["solver_status"]), "cot": float(attrs["cot"]),
            "verify": all(c.ok for c in checks), "file": str(path),
            "stages": [[name, status, it, round(sec, 1), *[round(c, 4) for c in cot]]
                       for name, status, it, sec, *cot in attrs["provenance"].get("stages", [])]}


def _size(config, gid):
    from gallop.gaits import get_gait
    from gallop.study import build_problem

    _, tr = build_problem(config, get_gait(gid), 2.0)
    return {"gait": gid, "grid": dict(config["grid"]), "vars": tr.layout.size, "cons": int(tr.lbg.size)}


def sweep_gait(config, gid, sweep):
    """The benchmark row of `gid` from a sweep's files at 2.0, 2.1 and 1.9 m/s."""
    row = _size(config, gid)
    row["cold"] = _measure(sweep / gid / "v2.00.h5", config)
    for speed in (2.1, 1.9):
        path = sweep / gid / f"v{speed:.2f}.h5"
        if path.exists():
            row[f"warm{speed:.1f}"] = _measure(path, config)
    return row


def bench_gait(config, gid, out, refine):
    """Cold at 2.0 m/s, warm steps to 2.1 and 1.9, and optionally the refined grid."""
    from gallop.gaits import get_gait
    from gallop.storage import read_solution
    from gallop.study import solve_to_file

    from gallop.provenance import provenance

    gait = get_gait(gid)
    row = _size(config, gid)
    seed = out / gid / "v2.00.h5"
    solve_to_file(config, gait, 2.0, seed, provenance=provenance(config))
    row["cold"] = _measure(seed, config)
    for speed in (2.1, 1.9):
        if row["cold"]["status"] != "Solve_Succeeded":
            break
        path = out / gid / f"v{speed:.2f}.h5"
        solve_to_file(config, gait, speed, path, read_solution(seed), seed, provenance(config))
        row[f"warm{speed:.1f}"] = _measure(path, config)
    if refine:
        refine_gait(config, row, out)
    return row


def refine_gait(config, row, out, sweep=None):
    """Add to `row` the warm-started solve at 2.0 m/s on a grid twice as fine, from the
    2.0 m/s file under `out` (or the sweep directory `sweep`)."""
    from gallop.config import merge
    from gallop.gaits import get_gait
    from gallop.storage import read_solution
    from gallop.study import solve_to_file

    from gallop.provenance import provenance

    if row["cold"]["status"] != "Solve_Succeeded":
        return row
    gid = row["gait"]
    seed = (sweep or out) / gid / "v2.00.h5"
    fine_cfg = merge(config, {"grid": {k: 2 * v for k, v in config["grid"].items()}})
    path = out / gid / "v2.00-fine.h5"
    solve_to_file(fine_cfg, get_gait(gid), 2.0, path, read_solution(seed), seed, provenance(fine_cfg))
    row["fine"] = _measure(path, fine_cfg)
    row["fine"]["grid"] = fine_cfg["grid"]
    row["cot_change_percent"] = 100 * (row["fine"]["cot"] - row["cold"]["cot"]) / row["cold"]["cot"]
    return row


def _cell(m):
    if m is None:
        return "-", "-", "-"
    ok = "pass" if m["verify"] else "FAIL"
    conv = "" if m["status"] == "Solve_Succeeded" else f" ({m['status']})"
    return f"{m['s']:.0f}", f"{m['it']}", f"{m['cot']:.4f} {ok}{conv}"


def print_table(out):
    rows = [json.loads(p.read_text()) for p in sorted(out.glob("*/benchmark.json"))]
    print("| gait | vars | cons | cold s | cold it | CoT 2.0, verify | 2.1 s | 2.1 it | CoT 2.1 |"
          " 1.9 s | 1.9 it | CoT 1.9 | fine s | fine it | CoT fine | change % |")
    print("|" + "---|" * 16)
    for r in rows:
        cells = [r["gait"], str(r["vars"]), str(r["cons"])]
        for key in ("cold", "warm2.1", "warm1.9", "fine"):
            cells += _cell(r.get(key))
        cells.append(f"{r['cot_change_percent']:+.1f}" if "cot_change_percent" in r else "-")
        print("| " + " | ".join(cells) + " |")
    cold = [r["cold"]["s"] for r in rows if r["cold"]["status"] == "Solve_Succeeded"]
    warm = [r[k]["s"] for r in rows for k in ("warm2.1", "warm1.9")
            if k in r and r[k]["status"] == "Solve_Succeeded"]
    if cold:
        print(f"\nmedian cold {statistics.median(cold):.0f} s over {len(cold)} converged"
              + (f"; median warm step {statistics.median(warm):.0f} s over {len(warm)}" if warm else ""))


def main():
    from gallop.config import load_config
    from gallop.gaits import FR_FIRST_IDS

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", type=Path)
    p.add_argument("--gaits", nargs="*", default=list(FR_FIRST_IDS))
    p.add_argument("--refine", action="store_true")
    p.add_argument("--force", action="store_true", help="re-run gaits already measured")
    p.add_argument("--table", action="store_true", help="only print the table of --out")
    p.add_argument("--out", type=Path, default=Path("results/benchmark"))
    p.add_argument("--from-sweep", type=Path, metavar="DIR",
                   help="read the cold and warm solves from a sweep's solutions directory")
    args = p.parse_args()
    if args.table:
        print_table(args.out)
        return
    config = load_config(args.config)
    c = {k: 1e6 * v for k, v in jacobian_cost(config).items()}
    print(f"node Jacobian per node: {c['mapped']:.1f} us mapped over 1000 nodes, {c['single']:.1f} us "
          f"per Python call; pinocchio computeRNEADerivatives {c['rnea']:.1f} us, with the feet's "
          f"kinematics derivatives {c['rnea_feet']:.1f} us; ratio (mapped) {c['mapped'] / c['rnea']:.2f} "
          f"and {c['mapped'] / c['rnea_feet']:.2f}", flush=True)
    print(f"dynamics constraint's Jacobian alone (18 x 78) per node: {c['residual']:.1f} us mapped "
          f"(analytic, as the NLP uses it; CasADi's AD {c['residual_ad']:.1f} us); pinocchio "
          f"computeRNEADerivatives with the feet's forces (fext) {c['rnea_fext']:.1f} us; "
          f"ratio {c['residual'] / c['rnea_fext']:.2f} (AD {c['residual_ad'] / c['rnea_fext']:.2f})",
          flush=True)
    for gid in args.gaits:
        record = args.out / gid / "benchmark.json"
        earlier = json.loads(record.read_text()) if record.exists() and not args.force else None
        if args.from_sweep:  # the sweep's files are read again; a refinement done is kept
            if not (args.from_sweep / gid / "v2.00.h5").exists():
                print(f"{gid}: no 2.00 m/s file under {args.from_sweep}", flush=True)
                continue
            row = sweep_gait(config, gid, args.from_sweep)
            if earlier and "fine" in earlier and earlier["cold"]["cot"] == row["cold"]["cot"]:
                row.update(fine=earlier["fine"], cot_change_percent=earlier["cot_change_percent"])
            elif args.refine:
                refine_gait(config, row, args.out, args.from_sweep)
        elif earlier:
            row = earlier
            if not args.refine or "fine" in row:
                continue
            row = refine_gait(config, row, args.out)  # measured earlier without --refine
        else:
            row = bench_gait(config, gid, args.out, args.refine)
        record.parent.mkdir(parents=True, exist_ok=True)
        record.write_text(json.dumps(row, indent=1))
        print(json.dumps(row), flush=True)
    print_table(args.out)


if __name__ == "__main__":
    main()
