import os

# One BLAS thread, as the `gallop` command sets before numpy loads: with two the same
# solve takes another floating point path (and can end in another local optimum).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
# MuJoCo picks its OpenGL backend when it is first imported: headless EGL, as `gallop animate`
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from gallop.config import load_config  # noqa: E402


@pytest.fixture(scope="session")
def config():
    return load_config()


@pytest.fixture(scope="session")
def robot(config):
    from gallop.robot import build_robot

    return build_robot(config)


@pytest.fixture(scope="session")
def dynamics(robot):
    from gallop.dynamics import build_dynamics

    return build_dynamics(robot)


@pytest.fixture(scope="session")
def solved(tmp_path_factory):
    """RG2 at 2.0 m/s on the test config's grid, solved cold through the CLI."""
    import subprocess
    import sys

    from gallop.config import REPO_ROOT

    out = tmp_path_factory.mktemp("solve") / "RG2" / "v2.00.h5"
    proc = subprocess.run([sys.executable, "-m", "gallop", "solve", "--gait", "RG2", "--speed", "2.0",
                           "--config", str(REPO_ROOT / "config" / "test.yaml"), "--out", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "RG2 v=2.00 m/s Solve_Succeeded" in proc.stdout
    return out
