"""What the environments share: keywords, spaces, agent names, rendering."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from . import _srmr

RENDER_MODES = ["human", "ansi", "rgb_array"]

#: The nine actions, in srmr's numbering (0 = NOP, then N clockwise to NW).
ACTIONS = list(_srmr.ACTIONS)

#: The 19 actions of the 3D cube model (``dimensions=3``, docs/cubes.md K2):
#: NOP, the faces E, W, N, S, U, D, then the edge diagonals.
CUBE_ACTIONS = list(_srmr.CUBE_ACTIONS)


def session(config: dict, render_mode: str | None):
    """A Rust session for environment keywords (checked there): a
    ``Session``, or a ``CubeSession`` with ``dimensions=3``."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(
            f"render_mode={render_mode!r}: expected None or one of {RENDER_MODES}"
        )
    return _srmr.session(config, 0)


def observation_space(bits: int, actions: int = 9) -> spaces.Dict:
    """A module's observation: its bits (uint8 0/1) and the action mask (int8)."""
    return spaces.Dict(
        {
            "observation": spaces.Box(0, 1, (bits,), np.uint8),
            "action_mask": spaces.Box(0, 1, (actions,), np.int8),
        }
    )


def agent_names(modules: int) -> list[str]:
    return [f"module_{i}" for i in range(modules)]


def render(s: _srmr.Session, mode: str | None):
    """The robot now, in `mode` (None for no render mode: a warning's worth)."""
    if mode is None:
        import gymnasium

        gymnasium.logger.warn("render() without a render_mode: give render_mode=")
        return None
    if mode == "ansi":
        return s.render_ansi()
    if mode == "rgb_array":
        return s.render_rgb()
    print(s.render_ansi(), end="")
    return None


def seed_of(seed) -> int | None:
    """A seed: None, or an int from 0 to 2**64 - 1."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed={seed!r}: expected an int or None")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed={seed}: expected 0 to 2**64 - 1")
    return int(seed)


def action_of(action, count: int = 9) -> int:
    """An action (0..count) from an int or NumPy integer; TypeError otherwise."""
    if isinstance(action, (bool, np.bool_)) or not isinstance(
        action, (int, np.integer)
    ):
        names = ACTIONS if count == 9 else CUBE_ACTIONS
        raise TypeError(
            f"action {action!r}: expected an int 0..{count - 1} (0 = NOP, 1..{count - 1} = {', '.join(names[1:])})"
        )
    return int(action)


class Common:
    """What the AEC and parallel environments share: the Rust session,
    agents, spaces, rendering."""

    def _setup(self, config: dict, render_mode: str | None):
        self._s = session(config, render_mode)
        self._config = config
        self.render_mode = render_mode
        self.possible_agents = agent_names(self._s.modules)
        bits, actions = self._s.observation_bits, self._s.actions
        #: 2, or 3 for the cube model.
        self.dimensions = self._s.dimensions
        self.observation_spaces = {
            a: observation_space(bits, actions) for a in self.possible_agents
        }
        self.action_spaces = {a: spaces.Discrete(actions) for a in self.possible_agents}
        self.max_cycles = self._s.steps
        self.agents = []

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def session(self):
        """The Rust session: cells, observations, masks, rewards."""
        return self._s

    @property
    def failed_moves(self) -> int:
        """Moves that failed this episode."""
        return self._s.failed_moves

    def render(self):
        return render(self._s, self.render_mode)

    def close(self):
        pass
