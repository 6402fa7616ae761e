"""The environments against the command line and against the model."""

import json

import numpy as np
import pytest

import srmr


def trace(run_srmr, tmp_path, *args):
    path = tmp_path / "trace.jsonl"
    run_srmr("play", *args, "--trace", path)
    lines = [json.loads(l) for l in path.read_text().splitlines()]
    return lines[0]["cells"], lines[1:]


def cells(e):
    return e.session.cells().tolist()


@pytest.mark.parametrize(
    "args, config",
    [
        (["--controller", "hand", "--seed", "5"], {}),
        (["--controller", "hand", "--seed", "9", "--world", "step:height=1"], {"world": "step:height=1"}),
        (["--controller", "random", "--seed", "3", "--order", "fixed"], {"order": "fixed"}),
        (["--controller", "random", "--seed", "4", "--modules", "8", "--order", "fixed"], {"order": "fixed", "modules": 8}),
    ],
)
def test_aec_follows_play_trace(run_srmr, tmp_path, args, config):
    """Driven by the actions `srmr play --trace` recorded, the AEC
    environment takes the same turns and reaches the same cells."""
    start, turns = trace(run_srmr, tmp_path, *args, "--steps", 30)
    e = srmr.env(max_cycles=30, **config)
    seed = int(args[args.index("--seed") + 1])
    e.reset(seed=seed)
    assert cells(e) == start
    for turn in turns:
        agent = e.agent_selection
        assert agent == f"module_{turn['module']}", turn
        assert cells(e)[turn["module"]] == turn["from"]
        e.step(srmr.ACTIONS.index(turn["action"]))
        assert cells(e)[turn["module"]] == turn["to"], turn
    assert all(e.truncations.values())


def test_failed_moves_are_counted_not_raised():
    e = srmr.env(modules=4)
    e.reset(seed=0)
    # A block of four on the ground: N for a bottom module is never legal.
    bottom = [i for i, (x, y) in enumerate(e.session.cells().tolist()) if y == 0]
    while int(e.agent_selection.split("_")[1]) not in bottom:
        e.step(0)
    before = e.session.cells().copy()
    mask = e.infos[e.agent_selection]["action_mask"]
    assert mask[1] == 0
    e.step(1)
    assert (e.session.cells() == before).all()
    assert e.failed_moves == 1


def test_rewards_add_up_to_the_episode_reward():
    for mode in ["centralized", "distributed"]:
        e = srmr.env(mode=mode, max_cycles=40)
        e.reset(seed=2)
        rng = np.random.default_rng(0)
        total = dict.fromkeys(e.possible_agents, 0.0)
        for agent in e.agent_iter():
            obs, _, _, trunc, _ = e.last()
            if trunc:
                e.step(None)
                continue
            e.step(int(rng.choice(np.flatnonzero(obs["action_mask"]))))
            for a, r in e.rewards.items():
                total[a] += r
        robot, modules = e.session.episode_reward()
        got = np.array([total[a] for a in e.possible_agents])
        want = modules if mode == "distributed" else np.full(15, robot)
        assert np.allclose(got, want), (mode, got, want)


def test_parallel_moves_fail_when_an_earlier_turn_took_their_room():
    p = srmr.parallel_env(modules=2, order="fixed")
    obs, infos = p.reset(seed=0)
    # Two modules side by side: each may climb onto the other (convex NE/NW);
    # both try, the second finds its support gone.
    masks = [obs[a]["action_mask"] for a in p.agents]
    assert masks[0][2] == 1 and masks[1][8] == 1
    _, _, _, _, infos = p.step({"module_0": 2, "module_1": 8})
    assert infos["module_0"]["failed"] is False
    assert infos["module_1"]["failed"] is True


def test_rgb_array_is_a_picture_of_the_robot():
    e = srmr.env(modules=6, render_mode="rgb_array", world="wall:height=2")
    e.reset(seed=0)
    img = e.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[0] > 50 and img.shape[1] > 50
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 3
    text = srmr.env(modules=6, render_mode="ansi", world="wall:height=2")
    text.reset(seed=0)
    assert "X" in text.render() and "#" in text.render()
