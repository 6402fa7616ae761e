"""The AEC environment: modules act in turns, and each move changes what
later modules see (srmr's model exactly)."""

from __future__ import annotations

from pettingzoo import AECEnv

from . import _spaces


def env(**kwargs) -> "SrmrEnv":
    """The AEC environment (see :class:`SrmrEnv` for the keywords)."""
    return SrmrEnv(**kwargs)


raw_env = env


class SrmrEnv(_spaces.Common, AECEnv):
    """srmr's sliding-square robot as a PettingZoo AEC environment.

    Keywords (all optional, the paper's defaults): ``modules`` (15),
    ``max_cycles`` or ``steps`` (T = 50), ``order`` ("shuffled", "fixed",
    "random"), ``observation`` ("moore", "extended", "moore-blocked"),
    ``prescreen``, ``support`` ("none", "one-hop", "multi-hop"), ``mode``
    ("centralized": every module gets the robot's reward; "distributed":
    its own), ``world`` (a terrain spec such as ``"step:height=2"``, a
    shape file, or a dict as in a config's ``[world]``), ``task``
    (``"goal:x=12,y=3"``, a dict as ``[task]``), ``action_mask``
    ("executable": NOP and the moves that would execute now; "allowed":
    what the observation space allows), ``rewards`` ("step": each time
    step's; "episode": the episode's, at its end), ``render_mode``;
    ``dimensions`` (2, or 3 for the sliding-cube model of docs/cubes.md:
    19 actions, 18-bit observations or 26 with ``corners=True``, and the
    support bit after them with ``support``; 3D worlds and tasks).

    Agents ``module_0`` ... take turns in the seeded turn order, drawn as
    ``srmr play --seed`` draws it. Rewards are paid when a time step's last
    turn is taken. An action that does not execute is a failed move: it is
    counted (``failed_moves``, ``info["failed"]``), never an error.
    Episodes end by truncation after T steps.
    """

    metadata = {
        "render_modes": _spaces.RENDER_MODES,
        "name": "srmr_v0",
        "is_parallelizable": True,
    }

    def __init__(self, render_mode: str | None = None, **config):
        super().__init__()
        self._setup(config, render_mode)
        self._index = {a: i for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: int | None = None, options: dict | None = None):
        self._s.reset(_spaces.seed_of(seed))
        agents = self.possible_agents
        self.agents = agents[:]
        self.rewards = dict.fromkeys(agents, 0.0)
        self._cumulative_rewards = dict.fromkeys(agents, 0.0)
        self.terminations = dict.fromkeys(agents, False)
        self.truncations = dict.fromkeys(agents, False)
        self.infos = {a: {"action_mask": self._s.mask(i), "failed": False} for i, a in enumerate(agents)}
        self._paid = False
        self.agent_selection = agents[self._s.current]

    def observe(self, agent):
        i = self._index[agent]
        # The selected agent's mask was made when it was selected, and
        # nothing has moved since: one mask a turn, not two. (Once the
        # episode is over no agent is selected by the order.)
        if agent == self.agent_selection and self._s.current is not None:
            mask = self.infos[agent]["action_mask"]
        else:
            mask = self._s.mask(i)
        return {"observation": self._s.observe(i), "action_mask": mask}

    def step(self, action):
        agent = self.agent_selection
        if self.truncations[agent] or self.terminations[agent]:
            self._was_dead_step(action)
            return
        module, failed, ended = self._s.act(_spaces.action_of(action, self._s.actions))
        self._cumulative_rewards[agent] = 0.0
        self.infos[agent]["failed"] = failed
        if self._paid:
            # The last step's rewards were for the turn after it.
            self.rewards = dict.fromkeys(self.agents, 0.0)
            self._paid = False
        if ended:
            for a, r in zip(self.agents, self._s.rewards().tolist()):
                self.rewards[a] = r
                self._cumulative_rewards[a] += r
            self._paid = True
            if self._s.over:
                self.truncations = dict.fromkeys(self.agents, True)
        nxt = self._s.current
        if nxt is None:
            self.agent_selection = self.agents[0]
        else:
            self.agent_selection = self.possible_agents[nxt]
            self.infos[self.agent_selection]["action_mask"] = self._s.mask(nxt)
        if self.render_mode == "human":
            self.render()
