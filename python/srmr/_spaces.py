"""What the environments share: keywords, spaces, agent names, rendering."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from . import _srmr

RENDER_MODES = ["human", "ansi", "rgb_array"]

#: The nine actions, in srmr's numbering (0 = NOP, then N clockwise to NW).
ACTIONS = list(_srmr.ACTIONS)


def session(config: dict, render_mode: str | None) -> _srmr.Session:
    """A Rust session for environment keywords (checked there)."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(
            f"render_mode={render_mode!r}: expected None or one of {RENDER_MODES}"
        )
    return _srmr.Session(config, 0)


def observation_space(bits: int) -> spaces.Dict:
    """A module's observation: its bits (uint8 0/1) and the action mask (int8)."""
    return spaces.Dict(
        {
            "observation": spaces.Box(0, 1, (bits,), np.uint8),
            "action_mask": spaces.Box(0, 1, (9,), np.int8),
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


def action_of(action) -> int:
    """An action (0..9) from an int or NumPy integer; TypeError otherwise."""
    if isinstance(action, (bool, np.bool_)) or not isinstance(
        action, (int, np.integer)
    ):
        raise TypeError(
            f"action {action!r}: expected an int 0..8 (0 = NOP, 1..8 = {', '.join(ACTIONS[1:])})"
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
        bits = self._s.observation_bits
        self.observation_spaces = {a: observation_space(bits) for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(9) for a in self.possible_agents}
        self.max_cycles = self._s.steps
        self.agents = []

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def session(self) -> _srmr.Session:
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
