"""pomona.HarvestEnv: Gymnasium's API, the env checker, determinism, the harvest loop's own choices
against `pomona run`, pickling into subprocesses; and datasets written from Python."""
import json
import multiprocessing
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import pomona

SRC = os.environ["POMONA_SOURCE_DIR"]
CLI = os.environ["POMONA_CLI"]
QUICKSTART = os.path.join(SRC, "scenarios", "quickstart.yaml")
# A small quickstart: oracle perception, ten fruit a tree, planners stopping on iterations.
SMALL = {"perception.kind": "oracle", "orchard.fruit.per_tree": 10, "planner.max_iterations": 20000,
         "planner.time_limit_s": 30}


def small_env(**kwargs):
    return pomona.HarvestEnv(pomona.Scenario.load(QUICKSTART, overrides=SMALL), **kwargs)


def without_wall_times(row):
    row = dict(row)
    row.pop("wall_time_s")
    row.pop("wall_stage_s")
    row["attempts"] = [{k: v for k, v in a.items() if k != "plan_wall_time_s"} for a in row["attempts"]]
    return row


def test_the_env_checker_passes():
    env = small_env()
    pomona.check_env(env, seed=3)
    env.close()


def test_spaces_and_observations():
    env = small_env(max_targets=16)
    obs, info = env.reset(seed=3)
    assert env.observation_space["targets"].shape == (16, 8)
    assert obs["base_rgb"].shape == (480, 640, 3) and obs["base_rgb"].dtype == np.uint8
    assert obs["base_depth"].dtype == np.float32 and obs["base_depth"].max() > 0.3
    valid = obs["target_mask"].astype(bool)
    assert valid.sum() >= 3 and not valid[valid.sum():].any()  # valid rows first
    rows = obs["targets"][valid]
    assert np.allclose(np.linalg.norm(rows[:, 3:6], axis=1), 1.0, atol=1e-5)  # unit approaches
    assert (rows[:, 6] > 0).all() and (rows[:, 6] <= 1).all() and (rows[:, 7] == 0).all()
    # The targets lie within the arm's reach of its base, about 0.8 m in front of the row.
    assert (np.abs(rows[:, 1]) < 1.5).all() and (rows[:, 2] > 0.3).all()
    with pytest.raises(ValueError, match="holds no open target"):
        env.step({"target": int(valid.sum()), "offset": [0.0, 0.0]})
    with pytest.raises(ValueError, match="offset"):
        env.step({"target": 0, "offset": [1.0, 0.0]})
    with pytest.raises(ValueError, match="target"):
        env.step({"target": -1})
    env.close()


def test_the_loops_own_choices_give_pomona_runs_episode(tmp_path):
    env = small_env()
    obs, info = env.reset(seed=5)
    start = info
    rewards, harvested, outcomes = [], 0, []
    while True:
        obs, reward, terminated, truncated, info = env.step(info["default_action"])
        rewards.append(reward)
        harvested += info["harvested"]
        outcomes += [a["status"] for a in info["attempts"]]
        if terminated or truncated:
            break
    row = info["episode"]
    args = [CLI, "run", QUICKSTART, "--seed", "5", "--episodes", "1", "--jobs", "1", "--out", str(tmp_path)]
    for k, v in SMALL.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args, check=True, capture_output=True)
    cli = json.loads(open(tmp_path / "episodes.jsonl").readline())
    assert without_wall_times(row) == without_wall_times(cli)
    assert outcomes == [a["status"] for a in cli["attempts"]]
    judged_in_bin = sum(f["in_bin"] for f in row["fruits"])
    assert judged_in_bin > 0 and harvested >= judged_in_bin
    # Rewards count from the first decision: what the scans before it did is not the policy's.
    assert harvested == info["in_bin"] - start["in_bin"]
    penalties = (info["branch_collisions"] - start["branch_collisions"]) + (info["dropped"] - start["dropped"])
    assert sum(rewards) == pytest.approx(harvested - 0.5 * penalties)


def test_the_same_actions_give_the_same_trajectory_and_others_another():
    env = small_env()

    def rollout(choose):
        obs, info = env.reset(seed=7)
        trace = []
        while True:
            action = choose(obs, info)
            obs, reward, terminated, truncated, info = env.step(action)
            trace.append((reward, obs["targets"].copy(), info["outcome"], info["sim_time_s"]))
            if terminated or truncated:
                return trace, without_wall_times(info["episode"])

    def last_turned(obs, info):
        return {"target": int(obs["target_mask"].sum()) - 1, "offset": np.array([0.2, -0.3], np.float32)}

    a, row_a = rollout(last_turned)
    b, row_b = rollout(last_turned)
    assert len(a) == len(b) and row_a == row_b
    for (ra, ta, oa, sa), (rb, tb, ob, sb) in zip(a, b):
        assert ra == rb and np.array_equal(ta, tb) and oa == ob and sa == sb
    _, row_default = rollout(lambda obs, info: info["default_action"])
    assert row_default != row_a
    env.close()


def test_the_time_limit_truncates():
    env = pomona.HarvestEnv(pomona.Scenario.load(QUICKSTART, overrides={**SMALL, "strategy.episode_time_limit_s": 20}))
    obs, info = env.reset(seed=5)
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(info["default_action"])
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and info["episode"]["hit_time_limit"]
    assert info["sim_time_s"] > 20 and steps < 5  # the untimed run picks for over 40 s
    assert any(f["outcome"] == "timeout" for f in info["episode"]["fruits"])
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.close()


def first_step(env_bytes, seed):
    env = pickle.loads(env_bytes)
    obs, info = env.reset(seed=seed)
    obs, reward, terminated, truncated, info = env.step(info["default_action"])
    env.close()
    return obs["targets"], reward, info["outcome"], info["sim_time_s"]


FORKED = """
import multiprocessing, pickle, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import test_env
env = test_env.small_env()
with multiprocessing.get_context("fork").Pool(1) as pool:
    there = pool.apply(test_env.first_step, (pickle.dumps(env), 3))
here = test_env.first_step(pickle.dumps(env), 3)
assert np.array_equal(here[0], there[0]) and here[1:] == there[1:], (here[1:], there[1:])
print("forked worker: same first step")
"""


def test_a_pickled_env_runs_in_a_subprocess():
    # As a vectorised wrapper does: the parent builds an env (for its spaces) and forks workers
    # that build their own from it before the parent renders; in a fresh interpreter, since this
    # one has rendered.
    out = subprocess.run([sys.executable, "-c", FORKED, os.path.dirname(__file__)], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    env = small_env()
    here = first_step(pickle.dumps(env), 3)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(first_step, (pickle.dumps(env), 3))
    assert np.array_equal(here[0], there[0]) and here[1:] == there[1:]
    # Forked after rendering: a clear error, not a child waiting for the parent's EGL threads.
    with multiprocessing.get_context("fork").Pool(1) as pool:
        with pytest.raises(RuntimeError, match="does not survive fork"):
            pool.apply(first_step, (pickle.dumps(env), 3))


def test_write_dataset_reports_progress_and_equals_the_clis(tmp_path):
    s = pomona.Scenario.load(QUICKSTART, seed=4)
    calls = []
    r = pomona.write_dataset(s, str(tmp_path / "py"), frames=4, frames_per_scene=2,
                             progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert r["frames_written"] == 4 and r["annotations"] > 0
    subprocess.run([CLI, "dataset", QUICKSTART, "--seed", "4", "--frames", "4", "--frames-per-scene", "2", "--out",
                    str(tmp_path / "cli")], check=True, capture_output=True)
    for sub in ("rgb/000003.png", "depth/000003.png", "masks/000003.png", "labels/000003.json", "annotations.json"):
        assert (tmp_path / "py" / sub).read_bytes() == (tmp_path / "cli" / sub).read_bytes(), sub
    # A field condition, as the CLI writes it.
    pomona.write_dataset(s, str(tmp_path / "py_dusk"), frames=2, conditions="dusk")
    subprocess.run([CLI, "dataset", QUICKSTART, "--seed", "4", "--frames", "2", "--conditions", "dusk", "--out",
                    str(tmp_path / "cli_dusk")], check=True, capture_output=True)
    for sub in ("rgb/000001.png", "annotations.json"):
        assert (tmp_path / "py_dusk" / sub).read_bytes() == (tmp_path / "cli_dusk" / sub).read_bytes(), sub
    with pytest.raises(ValueError, match="conditions"):
        pomona.write_dataset(s, str(tmp_path / "bad"), frames=2, conditions="night")
    with pytest.raises(ValueError, match="split"):
        pomona.write_dataset(s, str(tmp_path / "bad"), frames=2, split="train:0.5")
    with pytest.raises(ValueError, match="frames-per-scene"):
        pomona.write_dataset(s, str(tmp_path / "bad"), frames=2, frames_per_scene=0)

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        pomona.write_dataset(s, str(tmp_path / "stopped"), frames=3, progress=stop)
    r = pomona.write_dataset(s, str(tmp_path / "stopped"), frames=3, resume=True)
    assert r["frames_skipped"] == 1 and r["frames_written"] == 2


def test_scenarios_pickle():
    s = pomona.Scenario.load(QUICKSTART, overrides={"orchard.trees": 2}, seed=9)
    t = pickle.loads(pickle.dumps(s))
    assert t.to_dict() == s.to_dict() and t.seed == 9
