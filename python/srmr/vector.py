"""The batched environment: many robots stepped in one call, in Rust, with
the GIL released and threads across robots."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from . import _srmr
from ._spaces import seed_of


class VecEnv:
    """``num_envs`` robots of the same world stepped together.

    In step mode (the default) a call takes one action per module of every
    robot, ``actions[e * M + i]`` for module ``i`` of robot ``e``, with the
    parallel environment's semantics, and returns per-module arrays of
    ``E * M`` rows. With ``turns=True`` a call advances each robot's current
    module only (the AEC semantics, in a batch): ``actions[e]``, and ``obs``
    and ``action_mask`` rows are each robot's next module
    (``infos["agent"]``); rewards stay per module (``E * M``).

    ``step`` returns ``(obs, reward, terminated, truncated, infos)``:
    ``obs`` uint8 ``[rows, k]`` (observation bits), ``reward`` float32
    ``[E * M]``, ``terminated`` (always false: srmr's tasks have no terminal
    states) and ``truncated`` bool ``[rows]``, ``infos`` with
    ``action_mask`` uint8 ``[rows, 9]`` (``[rows, 19]`` in 3D), ``failed`` and, Gymnasium-style,
    ``final_obs`` with ``_final_obs``. A robot whose episode ends is reset
    in the same call (``metadata["autoreset_mode"]``). The arrays are
    allocated once and overwritten by every call: copy what you keep.

    Robot ``e`` is seeded with ``seed + e``; results do not depend on
    ``threads`` (0: one per core). Other keywords as :func:`srmr.env`'s.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int,
        *,
        seed: int = 0,
        threads: int = 0,
        turns: bool = False,
        **config,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs={num_envs!r}: expected an int")
        if num_envs < 1:
            raise ValueError(f"num_envs={num_envs}: must be at least 1")
        self._b = _srmr.Batch(config, int(num_envs), seed_of(seed), threads, turns)
        self.num_envs = int(num_envs)
        self.num_modules = self._b.modules
        self.turns = turns
        self.max_cycles = self._b.steps
        rows = self.num_envs if turns else self.num_envs * self.num_modules
        self.num_rows = rows
        bits, actions = self._b.observation_bits, self._b.actions
        #: Actions of the model: 9, or 19 with ``dimensions=3``.
        self.num_actions = actions
        self.single_observation_space = spaces.Box(0, 1, (bits,), np.uint8)
        self.single_action_space = spaces.Discrete(actions)
        self.observation_space = spaces.Box(0, 1, (rows, bits), np.uint8)
        self.action_space = spaces.MultiDiscrete(np.full(rows, actions))

    def _infos(self, mask, failed, final_obs, truncated, agent):
        infos = {"action_mask": mask, "failed": failed}
        if truncated.any():
            infos["final_obs"] = final_obs
            infos["_final_obs"] = truncated
        if self.turns:
            infos["agent"] = agent
        return infos

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, mask, _, _, truncated, failed, final_obs, agent = self._b.reset(seed_of(seed))
        return obs, self._infos(mask, failed, final_obs, truncated, agent)

    def step(self, actions):
        obs, mask, reward, terminated, truncated, failed, final_obs, agent = self._b.step(
            actions
        )
        return obs, reward, terminated, truncated, self._infos(
            mask, failed, final_obs, truncated, agent
        )

    def sample_actions(self) -> np.ndarray:
        """A uniformly random legal action per row of the current mask, from
        each robot's own seeded generator (overwritten by the next call)."""
        return self._b.sample_actions()

    def cells(self, e: int) -> np.ndarray:
        """Module cells of robot ``e``, ``[x, y]`` rows (``[x, y, z]`` in 3D)."""
        return self._b.cells(e)

    def close(self):
        pass
