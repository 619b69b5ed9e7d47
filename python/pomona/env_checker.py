"""check_env: the checks an environment must pass to be used as a Gymnasium-style environment
(after the spirit of Gymnasium's own env checker), and Pomona's promise of determinism."""
import pickle

import numpy as np

from .spaces import Space


def _equal(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


def _check_obs(env, obs, where):
    space = env.observation_space
    assert isinstance(obs, dict) and obs.keys() == space.keys(), f"{where}: observation keys {sorted(obs)}"
    for key, sub in space.spaces.items():
        value = obs[key]
        assert isinstance(value, np.ndarray), f"{where}: observation[{key!r}] is a {type(value).__name__}"
        assert value.dtype == sub.dtype, f"{where}: observation[{key!r}] is {value.dtype}, the space {sub.dtype}"
        assert sub.contains(value), f"{where}: observation[{key!r}] (shape {value.shape}) is outside {sub}"


def _rollout(env, seed, actions, steps=3):
    """reset(seed) and the given actions (None: sample `steps` of them); returns what happened."""
    obs, info = env.reset(seed=seed)
    _check_obs(env, obs, "reset")
    assert isinstance(info, dict), "reset: info is not a dict"
    trace = [("reset", obs)]
    taken = []
    sampler = env.action_space
    for k in range(len(actions) if actions is not None else steps):
        if actions is not None:
            action = actions[k]
        else:
            action = sampler.sample(mask={"target": obs["target_mask"], "offset": None})
            assert sampler.contains(action), f"action_space.sample() gave {action}, outside {sampler}"
        out = env.step(action)
        assert isinstance(out, tuple) and len(out) == 5, "step must return (obs, reward, terminated, truncated, info)"
        obs, reward, terminated, truncated, info = out
        _check_obs(env, obs, f"step {k}")
        assert isinstance(reward, float), f"step {k}: reward is a {type(reward).__name__}"
        assert isinstance(terminated, bool) and isinstance(truncated, bool), f"step {k}: flags are not bools"
        assert isinstance(info, dict), f"step {k}: info is not a dict"
        taken.append(action)
        trace.append((reward, terminated, truncated, obs))
        if terminated or truncated:
            try:
                env.step(action)
            except RuntimeError:
                pass
            else:
                raise AssertionError("step after the episode ended did not raise RuntimeError")
            break
    return trace, taken


def check_env(env, seed=0, steps=3):
    """Raises AssertionError naming the first check the environment fails:
    spaces with Gymnasium's fields; reset and step returning Gymnasium's tuples with observations
    inside observation_space; reset(seed) twice giving identical observations; the same actions
    giving identical trajectories; an invalid action refused with ValueError; and a pickled copy
    (as vectorised wrappers send to their workers) giving the same first observation."""
    for name in ("observation_space", "action_space"):
        space = getattr(env, name, None)
        assert isinstance(space, Space), f"{name} is not a pomona.spaces.Space"
        for field in ("shape", "dtype", "sample", "contains", "seed", "np_random"):
            assert hasattr(space, field), f"{name} has no {field}"
    for field in ("metadata", "render_mode", "np_random", "unwrapped", "close", "render"):
        assert hasattr(env, field), f"the env has no {field}"
    env.action_space.seed(seed)
    first, actions = _rollout(env, seed, None, steps)
    obs_again, _ = env.reset(seed=seed)
    assert _equal(first[0][1], obs_again), "reset(seed) twice gave different observations"
    again, _ = _rollout(env, seed, actions)
    assert _equal(first, again), "the same seed and actions gave different trajectories"
    obs, _ = env.reset(seed=seed)
    invalid = {"target": int(np.argmin(obs["target_mask"])), "offset": np.zeros(2, np.float32)}
    if obs["target_mask"].min() == 0:
        try:
            env.step(invalid)
        except ValueError:
            pass
        else:
            raise AssertionError("a target whose mask is 0 was accepted")
    copy = pickle.loads(pickle.dumps(env))
    try:
        obs_copy, _ = copy.reset(seed=seed)
        assert _equal(obs_copy, obs), "a pickled copy gave another first observation"
    finally:
        copy.close()
