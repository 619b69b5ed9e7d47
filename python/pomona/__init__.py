"""Pomona: a physics-based orchard harvesting simulator.

    import pomona
    s = pomona.Scenario.load("scenarios/quickstart.yaml", overrides={"perception.kind": "oracle"}, seed=5)
    frame = pomona.render(s)               # numpy rgb, depth, instances and the fruit labels
    result = pomona.run(s, episodes=1)     # report.json as a dict, and the episodes
    env = pomona.HarvestEnv(s)             # one step a pick decision, Gymnasium's API
"""
from . import spaces
from ._core import Orchard, Scenario, SteppedEpisode, generate_orchard, render, run, write_dataset
from .env import HarvestEnv
from .env_checker import check_env

__all__ = ["HarvestEnv", "Orchard", "Scenario", "SteppedEpisode", "check_env", "generate_orchard", "render", "run",
           "spaces", "write_dataset"]
