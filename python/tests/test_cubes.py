"""The environments in 3D (dimensions=3, docs/cubes.md): PettingZoo's
checks, srmr-cubes' own episode loop, VecEnv, policies, bad input."""

import json

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test, seed_test

import srmr
from srmr import _srmr

CONFIGS = [
    {"dimensions": 3, "modules": 8},
    {"dimensions": 3, "modules": 12, "mode": "distributed", "order": "random",
     "action_mask": "allowed", "corners": True, "rewards": "episode"},
]


@pytest.mark.parametrize("config", CONFIGS)
def test_api(config):
    api_test(srmr.env(max_cycles=20, **config), num_cycles=30)


@pytest.mark.parametrize("config", CONFIGS)
def test_parallel_api(config):
    parallel_api_test(srmr.parallel_env(max_cycles=20, **config), num_cycles=30)


def test_seed():
    seed_test(lambda: srmr.env(max_cycles=20, **CONFIGS[0]), num_cycles=30)
    parallel_seed_test(lambda: srmr.parallel_env(max_cycles=20, **CONFIGS[1]), num_cycles=30)


def test_spaces_and_agents():
    e = srmr.env(dimensions=3, modules=18)
    a = e.possible_agents[0]
    assert e.possible_agents == [f"module_{i}" for i in range(18)]
    assert e.action_space(a).n == 19 == len(srmr.CUBE_ACTIONS)
    assert e.observation_space(a)["observation"].shape == (18,)
    assert e.observation_space(a)["action_mask"].shape == (19,)
    assert e.dimensions == 3 and srmr.env().dimensions == 2
    assert srmr.env(dimensions=3, corners=True).observation_space(a)["observation"].shape == (26,)
    e.reset(seed=0)
    assert e.session.cells().shape == (18, 3)
    assert sorted(map(tuple, e.session.cells().tolist()))[-1] == (2, 2, 1)  # 3×3×2


@pytest.mark.parametrize("order", ["shuffled", "random"])
def test_a_random_aec_run_is_srmr_cubes_episode(order):
    """Random legal actions in the AEC environment take the turns, and reach
    the cells, of srmr-cubes' own episode loop (the learners') replaying
    them with the same seed."""
    config = {"dimensions": 3, "modules": 12, "order": order, "max_cycles": 25}
    e = srmr.env(**config)
    e.reset(seed=7)
    rng = np.random.default_rng(1)
    actions, modules = [], []
    for agent in e.agent_iter():
        obs, _, _, trunc, _ = e.last()
        if trunc:
            e.step(None)
            continue
        a = int(rng.choice(np.flatnonzero(obs["action_mask"]))) if rng.random() < 0.8 else int(rng.integers(19))
        actions.append(a)
        modules.append(int(agent.split("_")[1]))
        e.step(a)
    cells, failed, turns = _srmr.cube_episode(config, 7, actions)
    assert turns.tolist() == modules
    assert (e.session.cells() == cells).all()
    assert e.failed_moves == failed and failed > 0


def test_parallel_moves_fail_when_an_earlier_turn_took_their_support():
    p = srmr.parallel_env(dimensions=3, modules=2, order="fixed")
    obs, _ = p.reset(seed=0)
    eu, wu = srmr.CUBE_ACTIONS.index("EU"), srmr.CUBE_ACTIONS.index("WU")
    assert obs["module_0"]["action_mask"][eu] == 1 and obs["module_1"]["action_mask"][wu] == 1
    _, rewards, _, _, infos = p.step({"module_0": eu, "module_1": wu})
    assert infos["module_0"]["failed"] is False and infos["module_1"]["failed"] is True
    assert rewards["module_0"] == 0.5  # centralized: the mean East displacement


def test_rewards_add_up_to_the_episode_reward():
    for mode in ["centralized", "distributed"]:
        p = srmr.parallel_env(dimensions=3, modules=8, mode=mode, max_cycles=30)
        obs, _ = p.reset(seed=4)
        rng = np.random.default_rng(0)
        total = np.zeros(8)
        while p.agents:
            acts = {a: int(rng.choice(np.flatnonzero(o["action_mask"]))) for a, o in obs.items()}
            obs, rewards, _, _, _ = p.step(acts)
            total += [rewards[a] for a in p.possible_agents]
        robot, modules = p.session.episode_reward()
        want = modules if mode == "distributed" else np.full(8, robot)
        assert np.allclose(total, want) and robot != 0, mode


def test_vec_env_shapes_autoreset_and_single_envs():
    v = srmr.VecEnv(3, seed=5, threads=2, dimensions=3, modules=8, max_cycles=4)
    obs, infos = v.reset(seed=5)
    assert obs.shape == (24, 18) and obs.dtype == np.uint8
    assert infos["action_mask"].shape == (24, 19) and v.single_action_space.n == 19
    assert v.cells(0).shape == (8, 3)
    singles = [srmr.parallel_env(dimensions=3, modules=8, max_cycles=4) for _ in range(3)]
    single_obs = [s.reset(seed=5 + e)[0] for e, s in enumerate(singles)]
    for step in range(4):
        actions = v.sample_actions().copy()
        obs, reward, terminated, truncated, infos = v.step(actions)
        for e, s in enumerate(singles):
            acts = {f"module_{i}": int(actions[e * 8 + i]) for i in range(8)}
            got, r, _, _, _ = s.step(acts)
            assert np.allclose(reward[e * 8:(e + 1) * 8], [r[a] for a in s.possible_agents])
            if step < 3:
                assert (obs[e * 8:(e + 1) * 8] == np.stack([got[a]["observation"] for a in s.possible_agents])).all()
            else:
                last = np.stack([got[a]["observation"] for a in s.possible_agents])
                assert (infos["final_obs"][e * 8:(e + 1) * 8] == last).all()
    assert truncated.all() and not terminated.any()
    # Reset in the same call: the start block again.
    assert (np.sort(v.cells(0), axis=0) == np.sort(srmr.env(dimensions=3, modules=8).session.cells(), axis=0)).all()


def test_vec_env_turn_mode():
    v = srmr.VecEnv(4, seed=1, turns=True, dimensions=3, modules=8, max_cycles=3)
    obs, infos = v.reset()
    assert obs.shape == (4, 18) and infos["action_mask"].shape == (4, 19)
    for _ in range(8 * 3):
        obs, reward, _, truncated, infos = v.step(v.sample_actions())
    assert reward.shape == (32,) and truncated.all()


@pytest.fixture(scope="module")
def policy_file(tmp_path_factory, srmr_bin):
    import subprocess

    path = tmp_path_factory.mktemp("cubes") / "p.json"
    args = [srmr_bin, "train", "--dimensions", "3", "--modules", "8", "--episodes", "200",
            "--seed", "3", "--out", path, "--curve", path.with_suffix(".csv")]
    done = subprocess.run(list(map(str, args)), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return path


def test_training_is_the_cli_s(policy_file):
    trained = srmr.train(dimensions=3, modules=8, episodes=200, seed=3)
    cli = json.loads(policy_file.read_text())
    py = json.loads(trained.to_json())
    assert cli["policies"] == py["policies"] and cli["config"] == py["config"]
    assert len(trained.curve["reward"]) == 200


def test_a_3d_policy_drives_the_3d_environments(policy_file, tmp_path, run_srmr):
    p = srmr.Policy.load(policy_file)
    assert p.dimensions == 3 and p.observation_bits == 18
    e = srmr.env(dimensions=3, modules=8, max_cycles=30)
    p.check(e)
    with pytest.raises(ValueError, match="2D"):
        p.check(srmr.env(modules=8))
    e.reset(seed=2)
    rng = np.random.default_rng(0)
    for agent in e.agent_iter():
        obs, _, _, trunc, _ = e.last()
        if trunc:
            e.step(None)
            continue
        probs = p.probabilities(obs)
        assert probs.shape == (19,) and abs(probs.sum() - 1) < 1e-9
        e.step(p.act(obs, rng))
    v = srmr.VecEnv(4, seed=0, dimensions=3, modules=8)
    obs, _ = v.reset()
    assert p.probabilities(obs).shape == (32, 19)
    obs, *_ = v.step(p.act(obs, rng))
    assert p.act(obs, greedy=True).shape == (32,)
    runs = p.evaluate(runs=3, seed=1)
    assert runs["reward"].shape == (3,)
    # Saved from Python, read by `srmr eval`.
    p.save(tmp_path / "back.json")
    assert "reward" in run_srmr("eval", "--policy", tmp_path / "back.json", "--runs", 2)


def test_ansi_shows_layers_top_first():
    e = srmr.env(dimensions=3, modules=12, render_mode="ansi")
    e.reset(seed=0)
    text = e.render()
    assert text.index("z = 1") < text.index("z = 0")
    assert text.count("#") == 12 and "===" in text


def test_rgb_array_is_a_growing_picture_of_the_cubes():
    e = srmr.env(dimensions=3, modules=8, render_mode="rgb_array", max_cycles=6)
    e.reset(seed=0)
    first = e.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 3
    rng = np.random.default_rng(0)
    for agent in e.agent_iter():
        obs, _, _, trunc, _ = e.last()
        e.step(None if trunc else int(rng.choice(np.flatnonzero(obs["action_mask"]))))
    last = e.render()
    # The window covers the start and every position since: it only grows.
    assert last.shape[0] >= first.shape[0] and last.shape[1] >= first.shape[1]
    e.reset(seed=0)
    assert (e.render() == first).all()


def test_render():
    render_test(lambda render_mode: srmr.env(dimensions=3, modules=8, render_mode=render_mode))


def _write(name, text, _dir=[]):
    import tempfile, os
    if not _dir:
        _dir.append(tempfile.mkdtemp())
    path = os.path.join(_dir[0], name)
    with open(path, "w") as f:
        f.write(text)
    return path


def test_3d_worlds_and_tasks():
    # A 3D shape file makes the environment 3D, its robot the start.
    e = srmr.env(world=_write("w.shape", "z = 1\n##\n##\nz = 0\n##X\n##X\n"))
    assert e.dimensions == 3 and len(e.possible_agents) == 8
    e.reset(seed=0)
    assert sorted(map(tuple, e.session.cells().tolist()))[0] == (0, 0, 0)
    # A 2D terrain is extruded across y; rolling West pays minus rolling East.
    assert srmr.env(dimensions=3, modules=8, world="step:height=1").dimensions == 3
    def total(task):
        p = srmr.parallel_env(dimensions=3, modules=8, max_cycles=10, task=task)
        obs, _ = p.reset(seed=2)
        rng = np.random.default_rng(1)
        while p.agents:
            acts = {a: int(rng.choice(np.flatnonzero(o["action_mask"]))) for a, o in obs.items()}
            obs, _, _, _, _ = p.step(acts)
        return p.session.episode_reward()[0]
    east, west = total("locomotion"), total("locomotion:direction=W")
    assert east != 0 and west == -east
    goal = srmr.VecEnv(2, dimensions=3, modules=8, task="goal:x=5,y=0")
    goal.reset(seed=0)


def test_prescreening_and_the_support_bit():
    e = srmr.env(dimensions=3, modules=8, prescreen=True, support="multi-hop", action_mask="allowed")
    a = e.possible_agents[0]
    assert e.observation_space(a)["observation"].shape == (19,)
    e.reset(seed=3)
    for _ in range(40):
        obs, _, term, trunc, _ = e.last()
        if term or trunc:
            break
        mask = obs["action_mask"]
        assert mask[0] == 1
        if obs["observation"][18]:
            assert mask.sum() == 1, "an unsupported module only takes NOP"
        e.step(int(np.flatnonzero(mask)[-1]))


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="dimensions: must be 2 or 3, not 4"):
        srmr.env(dimensions=4)
    with pytest.raises(ValueError, match="a target shape is a 2D task"):
        srmr.VecEnv(2, dimensions=3, task={"kind": "shape", "cells": [[0, 0]] * 15})
    with pytest.raises(ValueError, match="no module is grounded"):
        srmr.env(world=_write("float.shape", "z = 1\n##\n"))
    with pytest.raises(ValueError, match="observation: a 3D module observes the 18 cells"):
        srmr.parallel_env(dimensions=3, observation="extended")
    with pytest.raises(ValueError, match="corners: a 3D key"):
        srmr.env(corners=True)
    with pytest.raises(ValueError, match="modules"):
        srmr.env(dimensions=3, modules=0)
    e = srmr.env(dimensions=3, modules=8)
    e.reset(seed=0)
    with pytest.raises(ValueError, match="not an action"):
        e.step(19)
    with pytest.raises(ValueError, match="not an action"):
        srmr.VecEnv(1, dimensions=3, modules=8).step(np.full(8, 19))
    with pytest.raises(TypeError, match="0..18"):
        e.step(1.5)
    with pytest.raises(ValueError, match="from_theta"):
        srmr.Policy.from_theta(np.zeros((2, 19)), 1.0, dimensions=3)
