"""PettingZoo environment of an AGV fleet on a SUMO factory floor.

    env.py          the PettingZoo face: options, spaces, reset, step, render, close
    simulation.py   the SUMO process (libsumo start/reload, one per process), vehicles,
                    routes, and reading the robots' subscribed state into arrays
    control.py      applying the robots' speed, lane and route actions in SUMO
    zones.py        the shield's zone control: one robot in a junction at a time
    gridlock.py     telling a gridlock from a queue: each standing robot's chain of waits
    admission.py    the shield's station admission (an option): robots wait away from a busy station
    actions.py      how an action encodes those commands; action spaces and masks
    fleet.py        the robots' tasks: allocation, phases, docking, lifelong dispatch, parking
    tasks.py        making, allocating and streaming handling tasks (pure functions)
    observation.py  the four-quadrant feature math and the per-step observation assembly
    kernels.py      the observation's and the commands' per-robot loops, compiled with numba
    rewards.py      the paper's and the shaped reward terms and their per-step assembly
    records.py      per-robot metrics and episode records (idle time, watchdog, paths)
    floor.py        the static floor (aisles, stations, start places) and its routing tables
    slots.py        the route slot each exit of a junction takes by its heading (any floor)
    gui.py          sumo-gui's arguments and the robots' colours by phase
    render.py       matplotlib drawings of the floor, the robots and their paths
"""
from sumo_env.env import OBS_FEATURES, OBS_SIZE, AGVFleetEnv, ConfigError, SimulationError


def parallel_env(**kwargs) -> AGVFleetEnv:
    """Create the native ParallelEnv, e.g. parallel_env(layout="paper", num_robots=4, seed=0)."""
    return AGVFleetEnv(**kwargs)


__all__ = ["parallel_env", "AGVFleetEnv", "ConfigError", "SimulationError", "OBS_FEATURES", "OBS_SIZE"]
