#!/usr/bin/env python3
"""A planner sweep from Python: the same seeded episodes with each OMPL planner, as a table of
harvest, success rate and planning time per pick.

    PYTHONPATH=build/python python3 examples/python/planner_sweep.py scenarios/quickstart.yaml \\
        --planners RRTConnect,BITstar --episodes 2
"""
import argparse
import statistics

import pomona


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help="scenario YAML file")
    ap.add_argument("--planners", default="RRTConnect,RRT,BITstar", help="comma-separated planner.name values")
    ap.add_argument("--episodes", type=int, default=2)
    ap.add_argument("--seed", type=int, default=None, help="replaces the scenario's seed")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override")
    args = ap.parse_args()

    print(f"{'planner':12s} {'harvested':>10s} {'success':>8s} {'95 % interval':>15s} {'plan s/pick':>12s}")
    for planner in args.planners.split(","):
        s = pomona.Scenario.load(args.scenario, overrides=args.set + [f"planner.name={planner}"], seed=args.seed)
        out = pomona.run(s, episodes=args.episodes)
        r = out["report"]
        plans = [a["plan_wall_time_s"] for e in out["episodes"] for a in e["attempts"]]
        lo, hi = r["success_rate_wilson95"]
        print(f"{planner:12s} {r['fruits_harvested']:4d} of {r['fruits_total']:<3d} {100 * r['success_rate']:7.1f}% "
              f"{100 * lo:6.1f} - {100 * hi:5.1f}% {statistics.mean(plans) if plans else 0.0:12.3f}")


if __name__ == "__main__":
    main()
