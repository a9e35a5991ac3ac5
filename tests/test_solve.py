"""A coarse-grid solve end to end, and verify catching tampered files.

The solve runs once per session through the CLI (config/test.yaml's coarse grid).
"""

import json
import subprocess
import sys

import casadi as ca
import h5py
import numpy as np
import pytest

from gallop.config import REPO_ROOT
from gallop.verify import momentum_balance, solver_box_reach

TEST_CONFIG = str(REPO_ROOT / "config" / "test.yaml")


def gallop(*args):
    return subprocess.run([sys.executable, "-m", "gallop", *args], capture_output=True, text=True)


def _tampered(src, dst, edit):
    dst.write_bytes(src.read_bytes())
    with h5py.File(dst, "r+") as h5:
        edit(h5)
    return dst


def _failing(proc):
    return [line for line in proc.stdout.splitlines() if line.startswith("FAIL ")]


def test_solution_verifies(solved):
    proc = gallop("verify", str(solved))
    assert proc.returncode == 0, proc.stdout
    assert "PASS CoT quadrature vs stored" in proc.stdout
    assert "PASS gait class (claimed RG2, contact sequence RG2, lags RG2)" in proc.stdout


def test_file_layout(solved):
    with h5py.File(solved) as h5:
        n = h5["t"].shape[0]
        assert h5.attrs["schema"] == "gallop.solution/1" and h5.attrs["success"]
        assert h5["q"].shape == (n, 18) and h5["u"].shape == (n, 12) and h5["f"].shape == (n, 4, 3)
        assert h5["contact"].shape == (n, 4) and h5["footfall"].shape == (4, 2)
        assert list(h5["q"].attrs["names"][:6]) == ["base_x", "base_y", "base_z", "base_yaw",
                                                     "base_pitch", "base_roll"]
        assert np.all(np.diff(h5["t"][()]) >= 0) and h5["t"][0] == 0.0
        assert 0.0 < h5.attrs["cot"] < 2.0 and h5.attrs["warm_start"] == "cold"


def test_perturbed_torque_fails_residual(solved, tmp_path):
    def edit(h5):
        u = h5["u"][()]
        u[7, 3] += 0.5
        h5["u"][...] = u
    proc = gallop("verify", str(_tampered(solved, tmp_path / "t.h5", edit)))
    assert proc.returncode == 1
    assert any("inverse dynamics residual" in line for line in _failing(proc))


def test_swapped_contacts_fail_class(solved, tmp_path):
    def edit(h5):
        c = h5["contact"][()]
        h5["contact"][...] = c[:, [1, 0, 2, 3]]
    proc = gallop("verify", str(_tampered(solved, tmp_path / "c.h5", edit)))
    assert proc.returncode == 1
    assert any("gait class" in line for line in _failing(proc))


def test_moved_stance_velocity_fails(solved, tmp_path):
    def edit(h5):
        v, contact = h5["v"][()], h5["contact"][()]
        i = int(np.flatnonzero(contact[:, 0])[3])
        v[i, 9:12] += 0.3  # FR leg joint rates at a stance node
        h5["v"][...] = v
    proc = gallop("verify", str(_tampered(solved, tmp_path / "v.h5", edit)))
    assert proc.returncode == 1
    failed = " ".join(_failing(proc))
    assert "stance foot speed" in failed or "collocation consistency" in failed


def test_solution_on_a_solver_box_fails(solved, tmp_path):
    """Shrink the stored acceleration box onto the solution's largest |a|: only the
    solver-box check fails, as for the sweep that 600 rad/s^2 had shaped."""
    def edit(h5):
        prov = json.loads(h5.attrs["provenance"])
        prov["config"]["bounds"]["acceleration"] = float(np.abs(h5["a"][()]).max())
        h5.attrs["provenance"] = json.dumps(prov)
    proc = gallop("verify", str(_tampered(solved, tmp_path / "box.h5", edit)))
    assert proc.returncode == 1
    assert [line.split(":")[0] for line in _failing(proc)] == [
        "FAIL solver boxes not reached (accelerations, base rates; fraction)",
        f"FAIL (1 checks) {tmp_path / 'box.h5'}"]


def test_solver_box_reach_takes_the_larger_fraction():
    a, v = np.zeros((3, 18)), np.zeros((3, 18))
    a[1, 9], v[2, 0] = -300.0, 6.0
    bounds = {"acceleration": 1000.0, "base_speed": 15.0}
    assert solver_box_reach({"a": a, "v": v}, bounds) == pytest.approx(0.4)
    v[2, 0], v[0, 9] = 1.0, 20.0  # a joint's rate is the robot's limit, not a solver box
    assert solver_box_reach({"a": a, "v": v}, bounds) == pytest.approx(0.3)


def _ballistic(momentum_at):
    """Two 0.2 s domains of 2 Hermite-Simpson intervals under gravity alone (N = 10)."""
    t = np.r_[np.linspace(0.0, 0.2, 5), np.linspace(0.2, 0.4, 5)]
    weight = 12.454 * 9.81
    wrench = np.zeros((10, 6))
    wrench[:, 2] = -weight
    return momentum_balance(t, momentum_at(t), wrench, np.repeat([0, 1], 5), weight, 0.183)


def test_momentum_balance_of_a_falling_body():
    def falling(t):
        h = np.zeros((len(t), 6))
        h[:, 2] = 12.454 * (1.0 - 9.81 * t)  # m (vz0 - g t), N s
        return h
    assert _ballistic(falling)[0] < 1e-12


def test_momentum_balance_flags_a_flight_that_does_not_fall():
    # the momentum of every node unchanged while gravity acts: the whole weight impulse
    worst, domain = _ballistic(lambda t: np.zeros((len(t), 6)))
    assert worst == pytest.approx(1.0) and domain == 0


def test_warm_start_next_speed(solved, tmp_path):
    out = tmp_path / "v2.10.h5"
    proc = gallop("solve", "--gait", "RG2", "--speed", "2.1", "--config", TEST_CONFIG,
                  "--warm-start", str(solved), "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with h5py.File(out) as h5:
        assert h5.attrs["warm_start"] == str(solved)
        distance = h5["q"][-1, 0] - h5["q"][0, 0]
        assert abs(distance / h5["t"][-1] - 2.1) <= 0.01 + 1e-6
    assert gallop("verify", str(out)).returncode == 0


def _failed_neighbour(solved, tmp_path):
    """The solved 2.0 m/s file relabelled as a failed 2.1 m/s step warm-started from it."""
    def failed_at_2_1(h5):
        h5.attrs["success"], h5.attrs["speed"] = False, 2.1
        h5.attrs["solver_status"], h5.attrs["warm_start"] = "Maximum_Iterations_Exceeded", str(solved)
    return _tampered(solved, tmp_path / "v2.10.h5", failed_at_2_1)


def test_chain_past_failures_gives_up_beyond_the_gap(solved, tmp_path):
    """After a failed neighbour, a step 0.5 m/s from the last converged speed (more than
    solver.warm_gap_max) is recorded as Not_Attempted, not solved; exit 3."""
    failed = _failed_neighbour(solved, tmp_path)
    out = tmp_path / "v2.50.h5"
    proc = gallop("solve", "--gait", "RG2", "--speed", "2.5", "--config", TEST_CONFIG,
                  "--warm-start", str(failed), "--out", str(out))
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "RG2 v=2.50 m/s Not_Attempted" in proc.stdout and "warm_gap_max" in proc.stderr
    with h5py.File(out) as h5:
        assert not h5.attrs["success"] and h5.attrs["iterations"] == 0
        assert h5.attrs["warm_start"] == str(solved)  # the chain's nearest success


def test_step_over_a_failed_speed_is_not_halved(solved, tmp_path):
    """A step from the nearest success past a failed neighbour runs without half steps:
    its first half would repeat the neighbour's failed run. The file still records the
    run's solve config (its hash is today's: the point is valid)."""
    from gallop.config import load_config
    from gallop.provenance import solve_config_hash

    failed = _failed_neighbour(solved, tmp_path)
    out = tmp_path / "v2.20.h5"
    proc = gallop("solve", "--gait", "RG2", "--speed", "2.2", "--config", TEST_CONFIG,
                  "--warm-start", str(failed), "--out", str(out))
    assert "no half steps" in proc.stderr, proc.stderr
    with h5py.File(out) as h5:
        assert h5.attrs["warm_start"] == str(solved)
        prov = json.loads(h5.attrs["provenance"])
    assert not any("2.000 -> 2.100" in stage[0] for stage in prov["stages"]), prov["stages"]
    assert prov["config_hash"] == solve_config_hash(load_config(TEST_CONFIG))


def test_mirror_is_marked_and_classified(solved, tmp_path):
    out = tmp_path / "RG2-FL.h5"
    proc = gallop("mirror", str(solved), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out) as h5:
        assert h5.attrs["gait"] == "RG2-FL"
        assert h5.attrs["warm_start"].startswith("mirror of")
        assert '"mirrored": true' in h5.attrs["provenance"]
    proc = gallop("verify", str(out))
    assert "PASS gait class (claimed RG2-FL, contact sequence RG2-FL, lags RG2-FL)" in proc.stdout
    # the asymmetric trunk COM (y = 2.2 mm) leaves a residual that verify reports as it is
    assert "inverse dynamics residual" in proc.stdout


def test_qp_controller_reproduces_reference_on_the_orbit(solved):
    """On the stored nodes the tracking QP returns the optimised torques."""
    from gallop.config import load_config
    from gallop.robot import build_robot
    from gallop.simulate import Reference, TrackingQP
    from gallop.storage import read_solution

    config = load_config(TEST_CONFIG)
    sol = read_solution(solved)
    controller = TrackingQP(build_robot(config), config["simulation"], config["bounds"]["friction"])
    ref = Reference(sol)
    # flight nodes, and the first node of single-stance domains (where the stance foot's
    # acceleration is pinned to zero, as the QP asks): the torques are unique there
    first = np.r_[True, np.diff(sol["domain"]) != 0]
    nodes = [i for i in range(len(sol["t"]))
             if sol["contact"][i].sum() == 0 or (first[i] and sol["contact"][i].sum() == 1)]
    assert len(nodes) >= 4
    for i in nodes:
        r = ref.at(float(sol["t"][i]))
        u, ok = controller(r["q"], r["v"], r)
        assert ok and np.allclose(u, r["u"], atol=1e-2), (i, u - r["u"])  # N m, OSQP eps 1e-6


def test_simulate_writes_report(solved, tmp_path):
    cfg = tmp_path / "sim.yaml"
    cfg.write_text(f"# test\n{(REPO_ROOT / 'config' / 'test.yaml').read_text()}\n"
                   "simulation: {strides: 2}\n")
    out = tmp_path / "sim.json"
    proc = gallop("simulate", str(solved), "--config", str(cfg), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    import json

    report = json.loads(out.read_text())
    assert report["gait"] == "RG2" and report["strides_run"] == 2
    assert 0 <= report["strides_survived"] <= 2 and len(report["cot_per_stride"]) == report["strides_survived"]
    assert report["cot_optimised"] == pytest.approx(float(h5py.File(solved).attrs["cot"]))


def test_verify_file_from_before_a_new_key(solved, tmp_path):
    """A file whose stored config predates a key is judged with today's default for it."""
    import json

    def edit(h5):
        prov = json.loads(h5.attrs["provenance"])
        # a key verify reads, whose default (1e-2 m/s) is what the file was judged by
        del prov["config"]["verify"]["foot_speed"]
        h5.attrs["provenance"] = json.dumps(prov)
    proc = gallop("verify", str(_tampered(solved, tmp_path / "old.h5", edit)))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "PASS stance foot speed" in proc.stdout and "<= 0.01" in proc.stdout
    assert "PASS CoT quadrature vs stored" in proc.stdout and "CoT between nodes" in proc.stdout


def test_mirrored_twin_start_verifies_as_the_gait():
    """guess.mirror_twin's start: RG2-FL solved cold, mirrored onto RG2 and re-solved
    there. The A1 is nearly symmetric, so the re-solve stays in the twin's basin (its
    CoT within 5% of the twin's), is classified as RG2 and passes every check. (How
    few iterations the mirror needs is a measurement: benchmarks, docs/measurements.md.)"""
    from gallop.config import load_config
    from gallop.gaits import get_gait
    from gallop.solve import _mirrored_twin
    from gallop.study import build_problem, solution_record
    from gallop.verify import verify_solution

    config = load_config(TEST_CONFIG)
    _, tr = build_problem(config, get_gait("RG2"), 2.0)
    result = _mirrored_twin(tr, config)
    assert result.success, result.stages
    assert result.stages[0][0].startswith("RG2-FL torque")
    assert result.stages[-1][0] == "mirrored RG2-FL"
    twin_cot = result.stages[-2][-1]  # the twin's own solve ends just before the mirror's
    assert result.cot == pytest.approx(twin_cot, rel=0.05)
    checks, _ = verify_solution(solution_record(tr, result, {"provenance": {}, "warm_start": "cold"}),
                                config)
    assert all(c.ok for c in checks), [c.name for c in checks if not c.ok]


def test_failed_twin_is_returned_mirrored(monkeypatch):
    """A twin that does not converge is still returned as a point of the gait's own
    layout, mirrored (FR hip abduction = -FL's of the twin), not as the twin's point."""
    import gallop.solve as solve
    from gallop.config import load_config
    from gallop.gaits import get_gait
    from gallop.guess import guess_trajectory
    from gallop.robot import coordinate_names
    from gallop.solve import SolveResult
    from gallop.study import build_problem

    config = load_config(TEST_CONFIG)
    _, tr = build_problem(config, get_gait("RG2"), 2.0)
    names = coordinate_names(tr.robot.model)
    twin_x = {}

    def failed_cold(twin_tr, cfg, accept=None):
        traj = guess_trajectory(twin_tr.robot, twin_tr.gait, 2.0, twin_tr.intervals, cfg["guess"],
                                0.36)
        traj["q"][:, 6:] += np.random.default_rng(0).uniform(-0.05, 0.05, traj["q"][:, 6:].shape)
        x = twin_tr.pack(traj)
        twin_x["traj"] = twin_tr.unpack(x)
        status = "Maximum_Iterations_Exceeded"
        return SolveResult(False, status, 3, 1.0, x, np.zeros(x.size), np.zeros(twin_tr.lbg.size),
                           0.5, [("cot", status, 3, 1.0, 0.5)])

    monkeypatch.setattr(solve, "solve_cold", failed_cold)
    result = solve._mirrored_twin(tr, config)
    assert not result.success and result.stages[0][0] == "RG2-FL cot"
    assert result.x.size == tr.layout.size and result.lam_g.size == tr.lbg.size
    mine = tr.unpack(result.x)
    # compared at the knots: the resampling onto the same grid re-interpolates midpoints
    knots = np.concatenate([np.flatnonzero(mine["domain"] == d)[::2]
                            for d in range(tr.gait.n_domains)])
    q, q_twin = mine["q"][knots], twin_x["traj"]["q"][knots]
    col = names.index
    np.testing.assert_allclose(q[:, col("FR_hip_joint")], -q_twin[:, col("FL_hip_joint")], atol=1e-9)
    np.testing.assert_allclose(q[:, col("RL_thigh_joint")], q_twin[:, col("RR_thigh_joint")], atol=1e-9)


@pytest.mark.slow
def test_grid_continuation_refines_every_guess(tmp_path):
    """Two guesses on config.yaml's 3/2 coarse grid, each refined onto config/test.yaml's
    4/2 grid. (From 2/1, both refinements ended on points verify rejects.)"""
    import yaml

    study = yaml.safe_load((REPO_ROOT / "config" / "test.yaml").read_text())
    study["guess"] = {"stride_periods": [0.30, 0.36], "mirror_twin": False,
                      "coarse_grid": {"intervals_single": 3, "intervals_other": 2}}
    cfg = tmp_path / "continuation.yaml"
    cfg.write_text(yaml.safe_dump(study))
    out = tmp_path / "TG2.h5"
    proc = gallop("solve", "--gait", "TG2", "--speed", "2.0", "--config", str(cfg), "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    import json

    stages = [name for name, *_ in json.loads(h5py.File(out).attrs["provenance"])["stages"]]
    for period in ("0.3", "0.36"):  # torque and CoT on the coarse grid, then the refinement
        assert [s.split(" (")[0] for s in stages if f"(period {period} s" in s] == \
            ["torque", "cot", "refine"]
    assert gallop("verify", str(out)).returncode == 0


def test_chain_without_any_success_is_not_attempted(solved, tmp_path):
    """A warm start whose chain holds no converged solve (a failed or rejected cold
    seed) is recorded as Not_Attempted from that file, exit 3, without a traceback."""
    def failed_seed(h5):
        h5.attrs["success"], h5.attrs["solver_status"] = False, "Solve_Succeeded (rejected)"
    seed = _tampered(solved, tmp_path / "v2.00.h5", failed_seed)
    out = tmp_path / "v2.10.h5"
    proc = gallop("solve", "--gait", "RG2", "--speed", "2.1", "--config", TEST_CONFIG,
                  "--warm-start", str(seed), "--out", str(out))
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr and "no converged solve" in proc.stderr
    assert "RG2 v=2.10 m/s Not_Attempted" in proc.stdout
    with h5py.File(out) as h5:
        assert not h5.attrs["success"] and h5.attrs["iterations"] == 0
        assert h5.attrs["warm_start"] == str(seed)


def test_a_stopped_run_reports_its_violation():
    """The largest constraint violation at a stopped run's point, which a failed
    solve's choice of point ranks by: the constraints' own, shrinking as the run goes."""
    from gallop.config import load_config
    from gallop.gaits import get_gait
    from gallop.guess import guess_trajectory
    from gallop.solve import _run
    from gallop.study import build_problem

    config = load_config(TEST_CONFIG)
    _, tr = build_problem(config, get_gait("RG2"), 2.0)
    x0 = tr.pack(guess_trajectory(tr.robot, tr.gait, tr.speed, tr.intervals, config["guess"],
                                  config["guess"]["stride_periods"][0]))
    g = ca.Function("g", [tr.x], [tr.g])
    runs = [_run(tr, "torque", x0, config["solver"], n) for n in (1, 30)]
    for result in runs:
        gx = np.array(g(result.x)).ravel()
        assert not result.success
        assert result.violation == pytest.approx(max(np.max(tr.lbg - gx), np.max(gx - tr.ubg)))
    assert 0 < runs[1].violation < runs[0].violation


def test_landing_correction_moves_the_swing_feet(solved):
    """Raibert's correction: with the base 0.3 m/s too fast and 0.2 m/s drifting left,
    each swing foot's target moves by s k (dv_x, dv_y, 0), the stance feet's not at all."""
    import pinocchio as pin

    from gallop.config import load_config
    from gallop.robot import FEET, build_robot
    from gallop.simulate import Reference, TrackingQP
    from gallop.storage import read_solution

    config = load_config(TEST_CONFIG)
    robot = build_robot(config)
    sol = read_solution(solved)
    controller = TrackingQP(robot, config["simulation"], config["bounds"]["friction"])
    ref = Reference(sol)
    k, dv = config["simulation"]["foot_placement"], np.array([0.3, 0.2, 0.0])
    checked = 0
    for time in np.linspace(0, ref.period, 7, endpoint=False):
        r = ref.at(time)
        v = r["v"].copy()
        v[:2] += dv[:2]
        dq = controller._landing_correction(r["q"], v, r)
        data = robot.model.createData()

        def foot_at(q, fid):
            pin.forwardKinematics(robot.model, data, q)
            return pin.updateFramePlacement(robot.model, data, fid).translation.copy()

        for j, foot in enumerate(FEET):
            fid = robot.foot_frame_ids[foot]
            moved = foot_at(r["q"] + dq, fid) - foot_at(r["q"], fid)
            expected = 0.0 if r["contact"][j] else r["swing_progress"][j] * k * dv
            np.testing.assert_allclose(moved, expected, atol=2e-3 * (1 + 10 * np.abs(expected).max()))
            checked += not r["contact"][j] and r["swing_progress"][j] > 0.2
    assert checked >= 3
