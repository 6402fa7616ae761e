"""Random agents on the AEC environment: each module, at its turn, picks a
random action among those its mask says would execute.

    python python/examples/random_agents.py [--episodes 3]
"""

import argparse

import numpy as np

import srmr


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--world", default="flat", help='a terrain, e.g. "step:height=1"')
    args = ap.parse_args()
    env = srmr.env(modules=15, max_cycles=50, world=args.world)
    rng = np.random.default_rng(0)
    for episode in range(args.episodes):
        env.reset(seed=episode)
        total = 0.0
        for agent in env.agent_iter():
            obs, reward, terminated, truncated, info = env.last()
            total += reward
            if terminated or truncated:
                action = None
            else:
                action = int(rng.choice(np.flatnonzero(obs["action_mask"])))
            env.step(action)
        print(
            f"episode {episode}: robot reward {total / 15:.2f}, "
            f"{env.failed_moves} failed moves"
        )


if __name__ == "__main__":
    main()
