"""GAPS in pure NumPy on srmr's VecEnv: 15 modules learn to roll East.

Centralized GAPS (the paper's Algorithm 1): one table theta[o, a] shared by
every module, a Boltzmann policy at inverse temperature beta, and after each
episode theta[o, a] += alpha * R * (C(o, a) - pi(a | o) N(o)), where C and N
count the episode's (observation, action) pairs and R is the robot's reward
(how far East its centre of mass went). The VecEnv in turn mode steps 64
robots at once, one module's turn each per call (srmr's model exactly:
each move changes what later modules see); the update adds the 64
episodes' updates, each at the paper's step size, as 64 updates in a row
would with the policy held fixed.

The learned table then becomes a srmr policy (Policy.from_theta), tested by
srmr's own test runs (SPEC section 9) and saved as a file that `srmr eval`,
`srmr play --policy` and `srmr export` read.

    python python/examples/numpy_gaps.py [--batches 120] [--out policy.json]
"""

import argparse
import time

import numpy as np

import srmr

MODULES, STEPS, ROBOTS = 15, 50, 64


def ramp(start, end, over, k):
    """The paper's schedules: linear from start to end over `over` episodes."""
    return start + (end - start) * min(k / over, 1.0)


def learn(batches, seed):
    rng = np.random.default_rng(seed)
    env = srmr.VecEnv(ROBOTS, seed=seed, turns=True, modules=MODULES, max_cycles=STEPS)
    weights = 1 << np.arange(8)  # observation bits -> table row
    theta = rng.uniform(-0.01, 0.01, (256, 9))
    curve = []
    obs, _ = env.reset(seed=seed)
    for b in range(batches):
        episodes = b * ROBOTS
        alpha = ramp(0.01, 0.001, 1500, episodes)
        beta = ramp(1.0, 3.0, 1500, episodes)
        z = beta * theta
        p = np.exp(z - z.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        cum = np.cumsum(p, axis=1)[:, :8]
        reward = np.zeros(ROBOTS)
        # Each turn's uniform numbers, drawn for the batch at once (the
        # same stream as a draw a turn), and its pairs (o, a) as entries
        # of the robots' count tables, counted at the batch's end.
        turns = MODULES * STEPS
        uniform = rng.random((turns, ROBOTS))
        pairs = np.empty((turns, ROBOTS), dtype=np.int64)
        offsets = np.arange(ROBOTS) * (256 * 9)
        for t in range(turns):
            o = obs @ weights
            a = (uniform[t][:, None] >= cum[o]).sum(axis=1)
            pairs[t] = offsets + o * 9 + a
            obs, r, _, _, _ = env.step(a)
            reward += r[::MODULES]  # centralized: every module gets the robot's
        c = np.bincount(pairs.ravel(), minlength=ROBOTS * 256 * 9).reshape(ROBOTS, 256, 9)
        n = c.sum(axis=2, keepdims=True)
        theta += alpha * np.einsum("e,eoa->oa", reward, c - p[None] * n)
        curve.append(reward.mean())
        if b % 20 == 0 or b == batches - 1:
            print(f"episodes {episodes + ROBOTS:6d}  mean reward {reward.mean():6.2f}")
    return theta, beta, curve


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batches", type=int, default=120, help="batches of 64 episodes")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", help="write the learned policy file here")
    args = ap.parse_args()
    start = time.perf_counter()
    theta, beta, _ = learn(args.batches, args.seed)
    took = time.perf_counter() - start
    policy = srmr.Policy.from_theta(theta, beta, modules=MODULES, steps=STEPS, seed=args.seed)
    test = policy.evaluate(runs=20, seed=1)
    print(
        f"test reward {test['reward'].mean():.2f} (sd {test['reward'].std(ddof=1):.2f}, "
        f"20 srmr test runs) after {args.batches * ROBOTS} episodes in {took:.0f} s"
    )
    if args.out:
        policy.save(args.out)
        print(f"wrote {args.out}")
    return float(test["reward"].mean())


if __name__ == "__main__":
    main()
