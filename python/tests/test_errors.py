"""Bad input from Python raises ValueError or TypeError with a clear
message; it never panics or crashes the interpreter."""

import numpy as np
import pytest

import srmr


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"modulez": 3}, TypeError, "modulez"),
        ({"modules": 0}, ValueError, "modules"),
        ({"modules": "many"}, ValueError, "modules"),
        ({"order": "sideways"}, ValueError, "order"),
        ({"observation": "psychic"}, ValueError, "observation"),
        ({"world": "lava:height=2"}, ValueError, "lava"),
        ({"world": "step:height=x"}, ValueError, "height"),
        ({"task": "goal:x=1"}, ValueError, "goal"),
        ({"action_mask": "all"}, ValueError, "action_mask"),
        ({"max_cycles": -1}, ValueError, "steps"),
        ({"max_cycles": 5, "steps": 5}, TypeError, "max_cycles"),
        ({"world": "missing.shape"}, ValueError, "missing.shape"),
        ({"render_mode": "film"}, ValueError, "render_mode"),
        ({"modules": 2**70}, ValueError, "too large"),
    ],
)
def test_bad_keywords(kwargs, error, words):
    with pytest.raises(error, match=words):
        srmr.env(**kwargs)


def test_bad_actions():
    e = srmr.env(modules=4)
    e.reset(seed=0)
    with pytest.raises(ValueError, match="not an action"):
        e.step(9)
    with pytest.raises(ValueError, match="not an action"):
        e.step(-1)
    with pytest.raises(TypeError, match="action"):
        e.step("E")
    with pytest.raises(TypeError, match="action"):
        e.step(1.0)
    e.step(0)  # the environment is still usable


def test_bad_arrays():
    v = srmr.VecEnv(2, modules=4)
    v.reset(seed=0)
    with pytest.raises(ValueError, match="expected 8"):
        v.step(np.zeros(7, np.int64))
    with pytest.raises(ValueError, match="1-D"):
        v.step(np.zeros((2, 4), np.int64))
    with pytest.raises(TypeError, match="dtype"):
        v.step(np.zeros(8, np.float64))
    with pytest.raises(ValueError, match=r"actions\[3\] = 12"):
        v.step(np.array([0, 0, 0, 12, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="num_envs"):
        srmr.VecEnv(0)
    p = srmr.parallel_env(modules=3)
    p.reset(seed=0)
    with pytest.raises(ValueError, match="module_7"):
        p.step({"module_7": 0})


def test_policy_for_another_observation_space(tmp_path):
    policy = srmr.train(modules=4, episodes=20)
    e = srmr.env(modules=4, observation="extended")
    e.reset(seed=0)
    with pytest.raises(ValueError, match="observes 8 bits"):
        policy.act(e.observe(e.agent_selection), 0)
    with pytest.raises(ValueError, match="observes"):
        policy.check(e)
    with pytest.raises(ValueError, match="0 or 1"):
        policy.probabilities(np.full(8, 2, np.uint8))
    bad = tmp_path / "bad.json"
    bad.write_text('{"not": "a policy"}')
    with pytest.raises(ValueError, match="bad.json"):
        srmr.Policy.load(bad)
    with pytest.raises(ValueError, match="u:"):
        policy._p.sample(np.zeros(8, np.uint8), np.array([1.5]))


def test_bad_training_config():
    with pytest.raises(ValueError, match="learner"):
        srmr.train(learner="magic")
    with pytest.raises(ValueError, match="episodes"):
        srmr.train(episodes=0)
    with pytest.raises(TypeError, match="positional"):
        srmr.train(modules=3, episodes=5, progress=lambda: None)


def test_bad_seeds_and_sizes():
    e = srmr.env(modules=3)
    with pytest.raises(ValueError, match="seed"):
        e.reset(seed=-1)
    with pytest.raises(TypeError, match="seed"):
        e.reset(seed="seven")
    with pytest.raises(ValueError, match="seed"):
        srmr.VecEnv(2, seed=-5)
    with pytest.raises(ValueError, match="limit"):
        srmr.VecEnv(2**21, modules=15)
    with pytest.raises(IndexError, match="module 9"):
        e.session.observe(9)
