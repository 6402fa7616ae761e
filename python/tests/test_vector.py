"""The batched environment: the same robots as the single environments,
in arrays, independent of the thread count."""

import numpy as np
import pytest

import srmr


def run(threads, turns=False, calls=120, **config):
    v = srmr.VecEnv(8, seed=11, threads=threads, turns=turns, max_cycles=25, **config)
    v.reset(seed=11)
    out = []
    for _ in range(calls):
        obs, reward, term, trunc, infos = v.step(v.sample_actions())
        out.append((obs.copy(), reward.copy(), trunc.copy(), infos["action_mask"].copy()))
    return out, v


def test_thread_count_does_not_change_results():
    a, _ = run(1)
    b, _ = run(2)
    for x, y in zip(a, b):
        for p, q in zip(x, y):
            assert np.array_equal(p, q)


def test_step_mode_is_the_parallel_env():
    """Robot e of a VecEnv seeded s is the parallel env seeded s + e."""
    v = srmr.VecEnv(3, seed=20, max_cycles=10)
    obs, infos = v.reset(seed=20)
    envs = [srmr.parallel_env(max_cycles=10) for _ in range(3)]
    firsts = [p.reset(seed=20 + e)[0] for e, p in enumerate(envs)]
    m = v.num_modules
    for step in range(10):
        for e, p in enumerate(envs):
            for i, a in enumerate(p.possible_agents):
                if step == 0:
                    assert np.array_equal(firsts[e][a]["observation"], obs[e * m + i])
        actions = v.sample_actions().copy()
        expect = []
        for e, p in enumerate(envs):
            acts = {a: int(actions[e * m + i]) for i, a in enumerate(p.possible_agents)}
            o, r, _, t, _ = p.step(acts)
            expect.append((o, r, t))
        final = step == 9
        obs, reward, term, trunc, infos = v.step(actions)
        for e, p in enumerate(envs):
            o, r, t = expect[e]
            for i, a in enumerate(p.possible_agents):
                assert reward[e * m + i] == np.float32(r[a])
                assert trunc[e * m + i] == t[a]
                got = infos["final_obs"][e * m + i] if final else obs[e * m + i]
                assert np.array_equal(got, o[a]["observation"])
    assert trunc.all() and not term.any()
    assert infos["_final_obs"].all()


def test_turn_mode_is_the_aec_env():
    v = srmr.VecEnv(2, seed=5, turns=True, max_cycles=6)
    obs, infos = v.reset(seed=5)
    envs = [srmr.env(max_cycles=6) for _ in range(2)]
    for e, aec in enumerate(envs):
        aec.reset(seed=5 + e)
    for _ in range(6 * 15):
        for e, aec in enumerate(envs):
            assert aec.agent_selection == f"module_{infos['agent'][e]}"
            want = aec.observe(aec.agent_selection)
            assert np.array_equal(obs[e], want["observation"])
            assert np.array_equal(infos["action_mask"][e], want["action_mask"])
        actions = v.sample_actions().copy()
        for e, aec in enumerate(envs):
            aec.step(int(actions[e]))
        obs, reward, term, trunc, infos = v.step(actions)
        for e, aec in enumerate(envs):
            for i, a in enumerate(aec.possible_agents):
                assert reward[e * 15 + i] == np.float32(aec.rewards[a])
    assert trunc.all()


def test_arrays_are_preallocated_and_typed():
    v = srmr.VecEnv(4, observation="extended", support="multi-hop")
    obs, infos = v.reset(seed=0)
    obs2, reward, term, trunc, infos2 = v.step(v.sample_actions())
    assert obs2 is obs and infos2["action_mask"] is infos["action_mask"]
    assert obs.shape == (60, 13) and obs.dtype == np.uint8
    assert infos["action_mask"].shape == (60, 9) and infos["action_mask"].dtype == np.uint8
    assert reward.shape == (60,) and reward.dtype == np.float32
    assert term.dtype == np.bool_ and trunc.shape == (60,)
    assert v.metadata["autoreset_mode"].name == "SAME_STEP"


def test_sampled_actions_are_legal():
    v = srmr.VecEnv(16, modules=10)
    obs, infos = v.reset(seed=1)
    failed = 0
    for _ in range(30):
        a = v.sample_actions()
        mask = infos["action_mask"]
        assert (mask[np.arange(len(a)), a] == 1).all()
        _, _, _, _, infos = v.step(a)
        failed += infos["failed"].sum()
    # In a parallel step an earlier turn can take a later move's room ...
    assert failed > 0
    # ... but a turn taken on its own mask always executes.
    t = srmr.VecEnv(16, modules=10, turns=True)
    obs, infos = t.reset(seed=1)
    for _ in range(300):
        _, _, _, _, infos = t.step(t.sample_actions())
        assert not infos["failed"].any()
