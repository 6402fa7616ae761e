"""Training from Python, policy files shared with the CLI, and policies
driving the environments."""

import json

import numpy as np
import pytest

import srmr


@pytest.fixture(scope="module")
def trained():
    return srmr.train(modules=6, episodes=300, seed=3)


def test_train_returns_the_policy_and_its_curve(trained):
    assert set(trained.curve) == {"episode", "reward", "alpha", "beta", "modules"}
    assert len(trained.curve["reward"]) == 300
    assert trained.config["modules"] == 6 and trained.seed == 3


def test_training_is_the_cli_s(run_srmr, tmp_path, trained):
    """srmr.train and `srmr train` with the same config and seed write the
    same policy file (but for the version string)."""
    out = tmp_path / "p.json"
    run_srmr("train", "--modules", 6, "--episodes", 300, "--seed", 3, "--out", out, "--curve", tmp_path / "c.csv")
    cli = json.loads(out.read_text())
    py = json.loads(trained.to_json())
    assert cli["policies"] == py["policies"] and cli["config"] == py["config"]


def test_save_and_load_round_trip(tmp_path, trained, run_srmr):
    path = tmp_path / "policy.json"
    trained.save(path)
    back = srmr.Policy.load(path)
    assert back.to_json() == trained.to_json()
    # and the CLI reads it
    assert "reward" in run_srmr("eval", "--policy", path, "--runs", 2)


def test_probabilities_and_actions(trained):
    e = srmr.env(modules=6)
    e.reset(seed=0)
    obs = e.observe(e.agent_selection)
    p = trained.probabilities(obs)
    assert p.shape == (9,) and abs(p.sum() - 1) < 1e-12
    a = trained.act(obs, np.random.default_rng(0))
    assert 0 <= a < 9 and p[a] > 0
    assert trained.act(obs, greedy=True) == int(np.argmax(p))
    many = np.stack([e.observe(x)["observation"] for x in e.possible_agents])
    assert trained.probabilities(many).shape == (6, 9)


def test_a_policy_drives_a_vec_env(trained):
    v = srmr.VecEnv(32, modules=6, seed=0)
    obs, _ = v.reset(seed=0)
    rng = np.random.default_rng(1)
    total = 0.0
    for _ in range(50):
        obs, reward, *_ = v.step(trained.act(obs, rng))
        total += reward.sum()
    assert np.isfinite(total)


def test_distributed_policies_pick_modules():
    d = srmr.train(modules=4, episodes=50, mode="distributed", seed=1)
    assert d.distributed
    obs = np.zeros((4, 8), np.uint8)
    assert d.probabilities(obs).shape == (4, 9)
    with pytest.raises(ValueError, match="distributed"):
        d.probabilities(np.zeros((3, 8), np.uint8))
    assert d.probabilities(np.zeros((3, 8), np.uint8), modules=[0, 1, 3]).shape == (3, 9)


def test_evaluate(trained):
    r = trained.evaluate(runs=5, seed=2)
    assert r["reward"].shape == (5,) and r["stuck"].dtype == np.bool_


def test_a_policy_drives_the_parallel_env(trained):
    p = srmr.parallel_env(modules=6)
    obs, _ = p.reset(seed=0)
    rng = np.random.default_rng(0)
    while p.agents:
        actions = trained.act(obs, rng)
        assert set(actions) == set(p.agents) and all(0 <= a < 9 for a in actions.values())
        obs, *_ = p.step(actions)
