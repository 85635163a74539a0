"""PettingZoo environment of an AGV fleet on a SUMO factory floor."""
from sumo_env.env import OBS_FEATURES, OBS_SIZE, AGVFleetEnv, ConfigError, SimulationError


def parallel_env(**kwargs) -> AGVFleetEnv:
    """Create the native ParallelEnv, e.g. parallel_env(layout="paper", num_robots=4, seed=0)."""
    return AGVFleetEnv(**kwargs)


__all__ = ["parallel_env", "AGVFleetEnv", "ConfigError", "SimulationError", "OBS_FEATURES", "OBS_SIZE"]
