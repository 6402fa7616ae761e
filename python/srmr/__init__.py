"""srmr from Python: the sliding-square modular robot of Varshavskaya,
Kaelbling & Rus (IJRR 2008), simulated exactly by srmr's Rust core.

- :func:`env`: the PettingZoo AEC environment (modules act in turns).
- :func:`parallel_env`: the PettingZoo parallel environment.
- :class:`VecEnv`: many robots stepped in one call, for speed.
- :func:`train` and :class:`Policy`: srmr's learners, and the policy files
  the command line reads and writes.
- ``dimensions=3`` (a keyword of all three environments, and a key of
  ``train``): the 3D sliding-cube model of docs/cubes.md.

>>> import srmr
>>> e = srmr.env(modules=15, max_cycles=50)
>>> e.reset(seed=7)
>>> e.agent_selection in e.possible_agents
True
"""

from ._srmr import __version__
from ._spaces import ACTIONS, CUBE_ACTIONS
from .aec import SrmrEnv, env, raw_env
from .parallel import SrmrParallelEnv, parallel_env
from .policy import Policy, train
from .vector import VecEnv

__all__ = [
    "ACTIONS",
    "CUBE_ACTIONS",
    "Policy",
    "SrmrEnv",
    "SrmrParallelEnv",
    "VecEnv",
    "env",
    "parallel_env",
    "raw_env",
    "train",
    "__version__",
]
