import pytest

from gallop.config import load_config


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
