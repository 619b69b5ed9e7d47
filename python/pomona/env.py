"""HarvestEnv: a harvest episode as a Gymnasium-style environment, one step a pick decision.

It follows Gymnasium's Env API (reset, step, render, close, observation_space, action_space,
metadata, np_random, unwrapped) without depending on Gymnasium, so a user who has it can wrap or
register it unchanged. docs/python.md describes the observation, the action and the reward.
"""
import math

import numpy as np

from . import _core
from .spaces import Box, Dict, Discrete

# Columns of observation["targets"].
TARGET_COLUMNS = ("centre_x", "centre_y", "centre_z", "approach_x", "approach_y", "approach_z", "confidence",
                  "attempts")
MAX_OFFSET = math.pi / 4  # rad: an action turns a target's approach by at most this much


class HarvestEnv:
    """The harvest loop with a policy choosing each pick.

    scenario: a pomona.Scenario or a scenario file's path. At each step the policy names one of the
    open targets (a row of observation["targets"] whose target_mask is 1) and an approach offset
    (two angles, rad: up and sideways, each within 45 deg, capped at 45 deg in all); the episode
    runs that pick and on to the next decision. Reward: reward_harvest per fruit that reached the
    bin during the step, less penalty_collision per move that struck wood and penalty_drop per
    fruit that came off its stem without reaching the bin. Terminated when no target is left,
    truncated at the scenario's strategy.episode_time_limit_s.
    """

    metadata = {"render_modes": ["rgb_array"]}
    reward_range = (-math.inf, math.inf)
    spec = None

    def __init__(self, scenario, max_targets=64, reward_harvest=1.0, penalty_collision=0.5, penalty_drop=0.5,
                 render_mode=None):
        if isinstance(scenario, str):
            scenario = _core.Scenario.load(scenario)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: None or 'rgb_array'")
        if int(max_targets) < 1:
            raise ValueError(f"max_targets {max_targets}: at least 1")
        self.scenario = scenario
        self.render_mode = render_mode
        self._kwargs = dict(max_targets=int(max_targets), reward_harvest=float(reward_harvest),
                            penalty_collision=float(penalty_collision), penalty_drop=float(penalty_drop),
                            render_mode=render_mode)
        self.max_targets = int(max_targets)
        self.weights = (float(reward_harvest), float(penalty_collision), float(penalty_drop))
        sizes = scenario.camera_sizes
        spaces = {}
        for cam in ("base", "wrist"):
            h, w = sizes[cam]
            spaces[cam + "_rgb"] = Box(0, 255, (h, w, 3), np.uint8)
            spaces[cam + "_depth"] = Box(0.0, np.inf, (h, w), np.float32)
        spaces["targets"] = Box(-np.inf, np.inf, (self.max_targets, len(TARGET_COLUMNS)), np.float32)
        spaces["target_mask"] = Box(0, 1, (self.max_targets,), np.int8)
        self.observation_space = Dict(spaces)
        self.action_space = Dict({"target": Discrete(self.max_targets),
                                  "offset": Box(-MAX_OFFSET, MAX_OFFSET, (2,), np.float32)})
        self.np_random = np.random.default_rng(scenario.seed)
        self._episode = None  # the C++ engine, made on the first reset
        self._seed = scenario.seed
        self._index = -1
        self._rows = []     # the decision's target rows: indices into its arrays
        self._decision = None
        self._ended = True

    @property
    def unwrapped(self):
        return self

    # The observation of a decision, and the rows' indices into its arrays.
    def _observe(self, d):
        n = len(d["track"])
        rows = list(range(n))
        if n > self.max_targets:  # keep the harvest loop's own choice among the rows shown
            rows = sorted(set(rows[:self.max_targets - 1]) | {d["suggested"]})
        targets = np.zeros((self.max_targets, len(TARGET_COLUMNS)), np.float32)
        mask = np.zeros(self.max_targets, np.int8)
        if rows:
            targets[:len(rows), 0:3] = d["centre"][rows]
            targets[:len(rows), 3:6] = d["approach"][rows]
            targets[:len(rows), 6] = d["score"][rows]
            targets[:len(rows), 7] = d["attempts"][rows]
            mask[:len(rows)] = 1
        obs = {}
        for cam in ("base", "wrist"):
            frame = d[cam]
            space_rgb, space_depth = self.observation_space[cam + "_rgb"], self.observation_space[cam + "_depth"]
            obs[cam + "_rgb"] = frame["rgb"] if frame else np.zeros(space_rgb.shape, np.uint8)
            obs[cam + "_depth"] = frame["depth"] if frame else np.zeros(space_depth.shape, np.float32)
        obs["targets"] = targets
        obs["target_mask"] = mask
        return obs, rows

    def _default_action(self, d, rows):
        target = rows.index(d["suggested"]) if rows else 0
        return {"target": target, "offset": np.zeros(2, np.float32)}

    def _tallies(self, d):
        return {k: d[k] for k in ("in_bin", "dropped", "branch_collisions", "sim_time_s")}

    def reset(self, seed=None, options=None):
        """Starts an episode and runs it to its first pick decision.

        reset(seed=s) starts episode 0 of the scenario with seed s (as `pomona run --seed s`); a
        reset without a seed starts the next episode index of the same seed (episodes 1, 2, ...,
        as `pomona run --episodes N` numbers them); options={"episode": k} names the index.
        """
        if seed is not None:
            self._seed, self._index = int(seed), -1
            self.np_random = np.random.default_rng(seed)
        self._index += 1
        if options and "episode" in options:
            self._index = int(options["episode"])
        if self._episode is None:
            self._episode = _core.SteppedEpisode(self.scenario)
        self._episode.reset(self._seed, self._index)
        self._decision = self._episode.decision()
        self._ended = False
        obs, self._rows = self._observe(self._decision)
        info = {"seed": self._seed, "episode": self._index, "ended": self._episode.done,
                "default_action": self._default_action(self._decision, self._rows)}
        info.update(self._tallies(self._decision))
        return obs, info

    def _parse(self, action):
        if isinstance(action, dict):
            target, offset = action.get("target"), action.get("offset", (0.0, 0.0))
        else:
            target, offset = action, (0.0, 0.0)
        if not self.action_space["target"].contains(target):
            raise ValueError(f"action target {target!r}: an integer in [0, {self.max_targets})")
        offset = np.asarray(offset, np.float64)
        if offset.shape != (2,) or not np.all(np.isfinite(offset)) or np.any(np.abs(offset) > MAX_OFFSET + 1e-6):
            raise ValueError(f"action offset {offset.tolist()!r}: two angles (rad) within +-{MAX_OFFSET:.4f}")
        target = int(target)
        if target >= len(self._rows):
            raise ValueError(f"action target {target}: row {target} holds no open target "
                             f"(observation['target_mask'] has {len(self._rows)} valid rows)")
        return self._rows[target], offset

    def step(self, action):
        """Runs the chosen pick; returns (observation, reward, terminated, truncated, info)."""
        if self._episode is None or self._ended:
            raise RuntimeError("the episode has ended: call reset()")
        before = self._decision
        attempts_before = len(before["pick_attempts"])
        track = None
        if not self._episode.done:
            row, offset = self._parse(action)
            track = int(before["track"][row])
            self._episode.act(track, float(offset[0]), float(offset[1]))
        d = self._episode.decision()
        self._decision = d
        obs, self._rows = self._observe(d)
        harvested = d["in_bin"] - before["in_bin"]
        collisions = d["branch_collisions"] - before["branch_collisions"]
        dropped = d["dropped"] - before["dropped"]
        w_harvest, w_collision, w_drop = self.weights
        reward = float(w_harvest * harvested - w_collision * collisions - w_drop * dropped)
        attempts = d["pick_attempts"][attempts_before:]
        last = attempts[-1] if attempts else {}
        info = {"track": track, "attempts": attempts, "outcome": last.get("status"), "detail": last.get("detail"),
                "phase_s": last.get("phase_s", {}), "harvested": harvested, "collisions": collisions,
                "dropped_now": dropped}
        info.update(self._tallies(d))
        terminated = truncated = False
        if self._episode.done:
            self._ended = True
            row = self._episode.result()
            info["episode"] = row
            truncated = bool(row["hit_time_limit"])
            terminated = not truncated
        else:
            info["default_action"] = self._default_action(d, self._rows)
        return obs, reward, terminated, truncated, info

    def render(self):
        """The last camera frame's RGB (the wrist's if it has taken one), for render_mode 'rgb_array'."""
        if self.render_mode is None or self._decision is None:
            return None
        for cam in ("wrist", "base"):
            if self._decision[cam]:
                return self._decision[cam]["rgb"]
        return None

    def close(self):
        self._episode = None  # its worker thread ends with it
        self._ended = True

    # Pickled as what makes it: the scenario and the constructor's arguments (a fresh env, not
    # the episode under way), so vectorised wrappers can build it in their worker processes.
    def __getstate__(self):
        return {"scenario": self.scenario, "kwargs": self._kwargs}

    def __setstate__(self, state):
        self.__init__(state["scenario"], **state["kwargs"])

    def __repr__(self):
        return f"<HarvestEnv {self.scenario.name} seed {self._seed}>"
