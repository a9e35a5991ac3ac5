"""A coarse-grid solve end to end, and verify catching tampered files.

The solve runs once per session through the CLI (config/test.yaml's coarse grid).
"""

import subprocess
import sys

import h5py
import numpy as np
import pytest

from gallop.config import REPO_ROOT

TEST_CONFIG = str(REPO_ROOT / "config" / "test.yaml")


def gallop(*args):
    return subprocess.run([sys.executable, "-m", "gallop", *args], capture_output=True, text=True)


@pytest.fixture(scope="session")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve") / "RG2" / "v2.00.h5"
    proc = gallop("solve", "--gait", "RG2", "--speed", "2.0", "--config", TEST_CONFIG,
                  "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "RG2 v=2.00 m/s Solve_Succeeded" in proc.stdout
    return out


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
