"""File round trips, atomic writes and the CLI's errors on bad input."""

import subprocess
import sys

import h5py
import numpy as np
import pytest

from gallop.errors import ConfigError, StorageError
from gallop.storage import SCHEMA, read_solution, write_solution


def _record(n=5):
    rng = np.random.default_rng(0)
    return dict(t=np.linspace(0, 0.3, n), q=rng.normal(size=(n, 18)), v=rng.normal(size=(n, 18)),
                a=rng.normal(size=(n, 18)), u=rng.normal(size=(n, 12)), f=rng.normal(size=(n, 4, 3)),
                contact=np.ones((n, 4), bool), domain=np.zeros(n, int), footfall=np.zeros((4, 2)),
                durations=np.full(8, 0.05), impulse=np.zeros((8, 4, 3)),
                attrs=dict(gait="TG2", speed=2.0, success=True, solver_status="Solve_Succeeded",
                           cot=0.3, iterations=10, solve_time_s=1.0, warm_start="cold",
                           provenance={"git_commit": "x"}))


def test_round_trip(tmp_path):
    rec = _record()
    names = [f"c{i}" for i in range(18)]
    path = tmp_path / "s.h5"
    write_solution(path, rec, names, names[6:])
    back = read_solution(path)
    for key in ("t", "q", "v", "a", "u", "f", "contact", "domain", "footfall"):
        np.testing.assert_array_equal(back[key], rec[key])
    assert back["attrs"]["schema"] == SCHEMA and back["attrs"]["provenance"] == {"git_commit": "x"}
    assert back["names"] == names
    assert not list(tmp_path.glob(".*.tmp"))  # temp file renamed away


def test_foreign_and_corrupt_files(tmp_path):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as h5:
        h5["x"] = np.zeros(3)
    with pytest.raises(StorageError, match="not a gallop solution"):
        read_solution(foreign)
    corrupt = tmp_path / "corrupt.h5"
    corrupt.write_bytes(b"\x89HDF\r\n\x1a\n garbage")
    with pytest.raises(StorageError, match="not a readable HDF5"):
        read_solution(corrupt)
    with pytest.raises(StorageError, match="not found"):
        read_solution(tmp_path / "missing.h5")


def test_failed_write_leaves_nothing(tmp_path):
    rec = _record()
    del rec["q"]
    path = tmp_path / "s.h5"
    with pytest.raises(KeyError):
        write_solution(path, rec, [], [])
    assert list(tmp_path.iterdir()) == []


def test_unknown_config_key(tmp_path):
    from gallop.config import load_config

    bad = tmp_path / "bad.yaml"
    bad.write_text("grid: {intervals_single: 4, intervals_other: 2, colour: red}\n")
    with pytest.raises(ConfigError, match="grid.*colour"):
        load_config(overrides=[bad])


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gallop", *args], capture_output=True, text=True,
                          cwd=cwd)


@pytest.mark.parametrize("args, message", [
    (["--gait", "XG0", "--speed", "2.0"], "unknown gait id 'XG0'"),
    (["--gait", "TG2", "--speed", "-1"], "positive number"),
    (["--gait", "TG2", "--speed", "fast"], "must be a number"),
    (["--gait", "TG2", "--speed", "20"], "outside the search range"),
    (["--gait", "TG2", "--speed", "2.0", "--warm-start", "nope.h5"], "not found"),
])
def test_solve_bad_input(tmp_path, args, message):
    out = tmp_path / "out.h5"
    proc = _cli("solve", *args, "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) <= 2
    assert not out.exists()


def test_solve_foreign_warm_start_and_bad_config(tmp_path):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as h5:
        h5.attrs["schema"] = "other/1"
    out = tmp_path / "out.h5"
    proc = _cli("solve", "--gait", "TG2", "--speed", "2", "--warm-start", str(foreign),
                "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 2 and "not a gallop solution" in proc.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("gaits: [TG2]\nspeedz: 3\n")
    proc = _cli("solve", "--gait", "TG2", "--speed", "2", "--config", str(bad), "--out", str(out))
    assert proc.returncode == 2 and "config key" in proc.stderr
    assert not out.exists()


def test_files_get_the_umask_mode(tmp_path):
    """Not mkstemp's 0600: on a cluster's shared file system the group reads them."""
    import os

    old = os.umask(0o022)
    try:
        path = tmp_path / "s.h5"
        write_solution(path, _record(), [f"c{i}" for i in range(18)], [f"j{i}" for i in range(12)])
        assert path.stat().st_mode & 0o777 == 0o644
    finally:
        os.umask(old)


def test_slim_file_gives_back_the_decision_vector(tmp_path):
    """The file keeps the trajectory, single-precision multipliers and the few entries of
    x the trajectory does not determine: the warm start resumes at x itself."""
    from gallop.config import REPO_ROOT, load_config
    from gallop.gaits import get_gait
    from gallop.guess import guess_trajectory
    from gallop.robot import coordinate_names
    from gallop.solve import SolveResult, warm_start_vector
    from gallop.study import build_problem, solution_record

    config = load_config(REPO_ROOT / "config" / "test.yaml")
    robot, tr = build_problem(config, get_gait("TG2"), 2.0)
    rng = np.random.default_rng(1)
    x = tr.pack(guess_trajectory(robot, tr.gait, 2.0, tr.intervals, config["guess"], 0.36))
    x = x + 1e-3 * rng.normal(size=x.size)  # off the packed form: slacks, edge weights
    lam_x, lam_g = rng.normal(size=x.size) * 1e4, rng.normal(size=tr.lbg.size) * 1e4
    result = SolveResult(True, "Solve_Succeeded", 1, 1.0, x, lam_x, lam_g, 0.3)
    record = solution_record(tr, result, {"warm_start": "cold", "provenance": {}})
    path = tmp_path / "TG2.h5"
    write_solution(path, record, coordinate_names(robot.model), robot.joint_names)
    stored = read_solution(path)
    assert "x" not in stored["solver"] and stored["solver"]["lam_g"].dtype == np.float32
    assert 0 < stored["solver"]["x_index"].size < x.size / 2
    x_back, (lam_x_back, lam_g_back) = warm_start_vector(tr, stored)
    np.testing.assert_allclose(x_back, x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lam_g_back, lam_g, rtol=1e-7)
    np.testing.assert_allclose(lam_x_back, lam_x, rtol=1e-7)
