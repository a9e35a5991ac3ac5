import os

# One BLAS thread, as the `gallop` command sets before numpy loads: with two the same
# solve takes another floating point path (and can end in another local optimum).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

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
