"""Pomona: a physics-based orchard harvesting simulator.

    import pomona
    s = pomona.Scenario.load("scenarios/quickstart.yaml", overrides={"perception.kind": "oracle"}, seed=5)
    frame = pomona.render(s)               # numpy rgb, depth, instances and the fruit labels
    result = pomona.run(s, episodes=1)     # report.json as a dict, and the episodes
"""
from ._core import Orchard, Scenario, generate_orchard, render, run

__all__ = ["Orchard", "Scenario", "generate_orchard", "render", "run"]
