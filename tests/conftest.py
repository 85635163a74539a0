import pytest

import sumo_env


@pytest.fixture
def make_env():
    """Create environments that are always closed (libsumo runs one simulation per process)."""
    made = []

    def make(**kwargs):
        env = sumo_env.parallel_env(**kwargs)
        made.append(env)
        return env

    yield make
    for env in made:
        env.close()
