"""Throughput of the Python environments, on one core (a benchmark to run
and report, not a test): VecEnv module-steps/s with random legal actions
(its own sampler), and AEC turns/s with `last()` and a random legal action
each turn.

    python python/bench.py [--seconds 3]
"""

import argparse
import os
import random
import time

# One core means one: NumPy's OpenBLAS threads would otherwise spin beside
# the environment and take its time.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import srmr  # noqa: E402


def vec(seconds, envs=1024, **config):
    v = srmr.VecEnv(envs, seed=0, threads=1, **config)
    v.reset(seed=0)
    rows = v.num_rows
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        v.step(v.sample_actions())
        calls += 1
    took = time.perf_counter() - start
    per_call = envs if v.turns else rows
    return calls * per_call / took


def aec(seconds, **config):
    env = srmr.env(**config)
    pick = random.Random(0)
    turns, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.reset(seed=turns)
        for agent in env.agent_iter():
            obs, reward, terminated, truncated, info = env.last()
            if terminated or truncated:
                env.step(None)
                continue
            legal = obs["action_mask"].nonzero()[0]
            env.step(int(legal[pick.randrange(len(legal))]))
            turns += 1
    return turns / (time.perf_counter() - start)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0)
    s = ap.parse_args().seconds
    print(f"VecEnv, 1,024 robots of 15, executable masks: {vec(s) / 1e6:6.2f} M module-steps/s")
    print(f"VecEnv, the same, allowed masks:              {vec(s, action_mask='allowed') / 1e6:6.2f} M module-steps/s")
    print(f"VecEnv, turn mode:                            {vec(s, turns=True) / 1e6:6.2f} M turns/s")
    print(f"AEC env, 15 modules, last() + random legal:   {aec(s) / 1e3:6.0f} k turns/s")


if __name__ == "__main__":
    main()
