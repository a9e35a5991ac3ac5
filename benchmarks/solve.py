"""Solve benchmark: NLP size, cold and warm solve time and iterations per gait;
with --refine, the CoT change on a grid twice as fine (warm-started); and the cost
of the dynamics Jacobian per node next to pinocchio's computeRNEADerivatives.

    python benchmarks/solve.py [--config FILE] [--gaits TG2 RG2 ...] [--refine] [--out DIR]

Prints a table; writes the solutions it makes under --out (default results/benchmark).
"""

import argparse
import statistics
import time
from pathlib import Path

import numpy as np


def jacobian_cost(config):
    import pinocchio as pin

    from gallop.compiled import node_functions
    from gallop.dynamics import build_dynamics
    from gallop.robot import build_robot
    from gallop.config import REPO_ROOT

    robot = build_robot(config)
    funcs = node_functions(robot, build_dynamics(robot), True, REPO_ROOT / config["solver"]["cache_dir"])
    jac = funcs.node.jacobian()
    rng = np.random.default_rng(0)
    z = rng.uniform(-1, 1, 78)
    n = 2000
    start = time.perf_counter()
    for _ in range(n):
        jac(z, np.zeros(54))
    ours = (time.perf_counter() - start) / n
    data = robot.model.createData()
    q, v, a = z[:18], z[18:36], z[36:54]
    start = time.perf_counter()
    for _ in range(n):
        pin.computeRNEADerivatives(robot.model, data, q, v, a)
    theirs = (time.perf_counter() - start) / n
    return ours, theirs


def main():
    from gallop.config import load_config, merge
    from gallop.gaits import FR_FIRST_IDS, get_gait
    from gallop.storage import read_solution
    from gallop.study import build_problem, solve_to_file

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", type=Path)
    p.add_argument("--gaits", nargs="*", default=list(FR_FIRST_IDS))
    p.add_argument("--refine", action="store_true")
    p.add_argument("--out", type=Path, default=Path("results/benchmark"))
    args = p.parse_args()
    config = load_config(args.config)
    ours, theirs = jacobian_cost(config)
    print(f"node Jacobian (dynamics, foot kinematics; compiled, Python call included): "
          f"{ours * 1e6:.1f} us; pinocchio computeRNEADerivatives: {theirs * 1e6:.1f} us; "
          f"ratio {ours / theirs:.2f}")
    print("gait  vars  cons  cold_s  cold_it  cold_status  warm_s  warm_it  warm_status  CoT2.0"
          + ("  CoT_fine  change_%" if args.refine else ""))
    cold_t, warm_t = [], []
    for gid in args.gaits:
        gait = get_gait(gid)
        _, tr = build_problem(config, gait, 2.0)  # for the NLP size only
        seed = args.out / gid / "v2.00.h5"
        cold = solve_to_file(config, gait, 2.0, seed)
        warm = solve_to_file(config, gait, 2.1, args.out / gid / "v2.10.h5", read_solution(seed), seed) \
            if cold.success else None
        row = (f"{gid:5s} {tr.layout.size:5d} {tr.lbg.size:5d} {cold.solve_time_s:7.1f} "
               f"{cold.iterations:7d}  {cold.status[:18]:18s} ")
        cold_t.append(cold.solve_time_s)
        if warm is not None:
            warm_t.append(warm.solve_time_s)
            row += f"{warm.solve_time_s:6.1f} {warm.iterations:7d}  {warm.status[:18]:18s}"
        else:
            row += f"{'-':>6s} {'-':>7s}  {'-':18s}"
        row += f" {cold.cot:.4f}"
        if args.refine and cold.success:
            fine_cfg = merge(config, {"grid": {k: 2 * v for k, v in config["grid"].items()}})
            fine = solve_to_file(fine_cfg, gait, 2.0, args.out / gid / "v2.00-fine.h5",
                                 read_solution(seed), seed)
            row += f"  {fine.cot:.4f}  {100 * (fine.cot - cold.cot) / cold.cot:+7.2f}"
        print(row, flush=True)
    if cold_t:
        print(f"median cold {statistics.median(cold_t):.1f} s"
              + (f", median warm step {statistics.median(warm_t):.1f} s" if warm_t else ""))


if __name__ == "__main__":
    main()
