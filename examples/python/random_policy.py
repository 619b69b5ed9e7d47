#!/usr/bin/env python3
"""A random policy in pomona.HarvestEnv: each step picks a random open target with a random
approach offset, and the episode's harvest is compared with the harvest loop's own choices.

    PYTHONPATH=build/python python3 examples/python/random_policy.py scenarios/quickstart.yaml
"""
import argparse

import pomona


def run(env, seed, policy):
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total += reward
        steps += 1
        print(f"  step {steps:2d}: {info['outcome'] or '-':14s} reward {reward:+.1f}  "
              f"in the bin {info['in_bin']}, t = {info['sim_time_s']:.0f} s")
        if terminated or truncated:
            harvested = sum(f["outcome"] == "harvested" for f in info["episode"]["fruits"])
            return total, harvested, len(info["episode"]["fruits"]), "truncated" if truncated else "terminated"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help="scenario YAML file")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override")
    args = ap.parse_args()

    env = pomona.HarvestEnv(pomona.Scenario.load(args.scenario, overrides=args.set))
    env.action_space.seed(args.seed)

    def random_policy(obs, info):
        return env.action_space.sample(mask={"target": obs["target_mask"], "offset": None})

    results = {}
    for name, policy in (("random", random_policy), ("harvest loop", lambda obs, info: info["default_action"])):
        print(f"{name} policy, seed {args.seed}:")
        results[name] = run(env, args.seed, policy)
    env.close()
    print(f"{'policy':14s} {'reward':>7s} {'harvested':>10s}  end")
    for name, (total, harvested, fruit, end) in results.items():
        print(f"{name:14s} {total:7.1f} {harvested:4d} of {fruit:<3d}  {end}")


if __name__ == "__main__":
    main()
