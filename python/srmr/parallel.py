"""The parallel environment: every module chooses from what it sees at the
start of a time step; the moves then run in the step's turn order."""

from __future__ import annotations

import numpy as np
from pettingzoo import ParallelEnv

from . import _spaces


def parallel_env(**kwargs) -> "SrmrParallelEnv":
    """The parallel environment (keywords as :class:`srmr.aec.SrmrEnv`'s)."""
    return SrmrParallelEnv(**kwargs)


class SrmrParallelEnv(_spaces.Common, ParallelEnv):
    """srmr's robot as a PettingZoo parallel environment.

    ``step(actions)`` takes one action per module, all chosen from the
    observations at the step's start; they run in the step's (seeded) turn
    order, each as its turn comes, so a move that an earlier turn made
    impossible fails: ``info["failed"]`` says so (under the ``random``
    order a module may have several turns, or none). An agent missing
    from ``actions`` takes NOP. Keywords as :class:`srmr.aec.SrmrEnv`'s.
    """

    metadata = {"render_modes": _spaces.RENDER_MODES, "name": "srmr_v0"}

    def __init__(self, render_mode: str | None = None, **config):
        self._setup(config, render_mode)
        self._actions = np.zeros(self._s.modules, dtype=np.int64)

    def _observations(self):
        s = self._s
        obs, infos = {}, {}
        for i, a in enumerate(self.possible_agents):
            mask = s.mask(i)
            obs[a] = {"observation": s.observe(i), "action_mask": mask}
            infos[a] = {"action_mask": mask}
        return obs, infos

    def reset(self, seed: int | None = None, options: dict | None = None):
        self._s.reset(_spaces.seed_of(seed))
        self.agents = self.possible_agents[:]
        return self._observations()

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("the episode is over; call reset()")
        index = {a: i for i, a in enumerate(self.possible_agents)}
        self._actions[:] = 0
        for a, action in actions.items():
            if a not in index:
                raise ValueError(f"{a!r} is not an agent of this environment")
            self._actions[index[a]] = _spaces.action_of(action, self._s.actions)
        failed = self._s.step(self._actions).tolist()
        rewards = dict(zip(self.possible_agents, self._s.rewards().tolist()))
        over = self._s.over
        obs, infos = self._observations()
        for a, f in zip(self.possible_agents, failed):
            infos[a]["failed"] = f
        terminations = dict.fromkeys(self.possible_agents, False)
        truncations = dict.fromkeys(self.possible_agents, over)
        if over:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminations, truncations, infos
