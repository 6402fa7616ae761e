"""Watch a policy: run it in the AEC environment and save the rgb_array
frames, one per time step, as an animated GIF (needs Pillow).

    python python/examples/watch.py POLICY.json [--out run.gif] [--seed 0]

POLICY is any srmr policy file: `srmr train --out`, `srmr.train(...).save`,
or the NumPy GAPS example's `--out`.
"""

import argparse

import numpy as np
from PIL import Image

import srmr


def frames(policy, seed):
    config = policy.config
    env = srmr.env(
        modules=config["modules"],
        max_cycles=config["test"]["steps"],
        observation=config["observation"],
        prescreen=config["prescreen"],
        support=config["support"],
        render_mode="rgb_array",
        **{k: config[k] for k in ("world", "task") if k in config},
    )
    policy.check(env)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    pictures = [env.render()]
    for agent in env.agent_iter():
        obs, _, terminated, truncated, _ = env.last()
        if terminated or truncated:
            env.step(None)
            continue
        module = env.possible_agents.index(agent)
        env.step(policy.act(obs, rng, modules=module if policy.distributed else None))
        if env.session.at_step_start or env.session.over:
            pictures.append(env.render())
    return pictures


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--out", default="run.gif")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    pictures = frames(srmr.Policy.load(args.policy), args.seed)
    # Each frame's window covers every position before it, so windows grow
    # right and up as the robot goes: pad all to the largest.
    h = max(p.shape[0] for p in pictures)
    w = max(p.shape[1] for p in pictures)
    padded = []
    for p in pictures:
        canvas = np.full((h, w, 3), 255, np.uint8)
        canvas[h - p.shape[0] :, : p.shape[1]] = p
        padded.append(Image.fromarray(canvas))
    padded[0].save(args.out, save_all=True, append_images=padded[1:], duration=150, loop=0)
    print(f"wrote {args.out} ({len(padded)} frames, {w}x{h})")


if __name__ == "__main__":
    main()
