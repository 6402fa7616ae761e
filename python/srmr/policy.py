"""Learned policies from Python: train with srmr's learners, load and save
the CLI's policy files, and act in any of the environments."""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from . import _srmr


class Policy:
    """A policy file: one policy (centralized) or one per module
    (distributed), with the config and seed that learned it.

    Observations are bits as the environments give them: ``[k]`` for one,
    ``[N, k]`` for many, or an AEC observation dict. For a distributed
    policy, row ``r`` is module ``r mod M`` (a robot's modules, or a
    ``VecEnv``'s rows) unless ``modules=`` says which module each row is.
    """

    def __init__(self, inner: _srmr.Policy, curve: dict | None = None):
        self._p = inner
        #: The learning curve of the trial that made it (``srmr.train``
        #: only): arrays ``episode``, ``reward``, ``alpha``, ``beta``, ``modules``.
        self.curve = curve

    @classmethod
    def load(cls, path) -> "Policy":
        """Reads a policy file (``srmr train --out``'s, 2D or 3D)."""
        return cls(_srmr.Policy.load(os.fspath(path)))

    @classmethod
    def from_json(cls, text: str) -> "Policy":
        return cls(_srmr.Policy.from_json(text))

    @classmethod
    def from_theta(cls, theta, beta: float, seed: int = 0, **config) -> "Policy":
        """A tabular policy from parameters learned elsewhere (say, by your
        own learner on a ``VecEnv``): ``theta`` ``[observations, 9]``, or
        ``[modules, observations, 9]`` with ``mode="distributed"``; the
        keywords are ``srmr train`` config keys (observation, world, task).
        It can then be saved, evaluated, and read by ``srmr eval`` and
        ``srmr export``."""
        theta = np.ascontiguousarray(theta, dtype=np.float64)
        return cls(_srmr.Policy.from_theta(theta, float(beta), config, seed))

    def save(self, path) -> None:
        """Writes the policy file, as ``srmr train --out`` does."""
        self._p.save(os.fspath(path))

    def to_json(self) -> str:
        return self._p.to_json()

    @property
    def config(self) -> dict:
        """The full config that learned it."""
        return json.loads(self._p.config_json())

    @property
    def seed(self) -> int:
        return self._p.seed

    @property
    def distributed(self) -> bool:
        return self._p.distributed

    @property
    def observation_bits(self) -> int:
        return self._p.observation_bits

    @property
    def dimensions(self) -> int:
        """2, or 3 for a cube policy (``srmr train --dimensions 3``)."""
        return self._p.dimensions

    def theta(self, k: int = 0) -> np.ndarray:
        """Parameters of policy ``k``, ``[rows, 9]``."""
        return self._p.theta(k)

    @staticmethod
    def _bits(obs):
        return obs["observation"] if isinstance(obs, dict) else obs

    def probabilities(self, obs, modules=None) -> np.ndarray:
        """``pi(a | o)``: ``[N, 9]`` (``[9]`` for one observation; 19
        actions for a 3D policy)."""
        bits = self._bits(obs)
        p = self._p.probabilities(bits, modules)
        return p[0] if np.ndim(bits) == 1 else p

    def act(self, obs, rng=None, modules=None, greedy: bool = False):
        """Actions drawn from the policy (an int for one observation, else
        an int64 array; a dict of agents' observations, as the parallel
        environment gives them, gets a dict of actions); ``rng`` is a
        ``numpy.random.Generator`` or a seed. ``greedy=True`` takes the most
        probable action instead."""
        if isinstance(obs, dict) and "observation" not in obs:
            agents = list(obs)
            index = [int(a.rsplit("_", 1)[1]) for a in agents]
            bits = np.stack([obs[a]["observation"] for a in agents])
            chosen = self.act(bits, rng, index if self.distributed else None, greedy)
            return dict(zip(agents, chosen.tolist()))
        bits = self._bits(obs)
        if greedy:
            a = self._p.greedy(bits, modules)
        else:
            if rng is None:
                raise TypeError("act() needs rng= (a numpy Generator or a seed), or greedy=True")
            rng = np.random.default_rng(rng)
            n = 1 if np.ndim(bits) == 1 else len(bits)
            a = self._p.sample(bits, rng.random(n), modules)
        return int(a[0]) if np.ndim(bits) == 1 else a

    def check(self, env) -> None:
        """Raises ``ValueError`` unless the environment (AEC, parallel or a
        keyword dict) gives the observations this policy reads."""
        config = env if isinstance(env, dict) else env._config
        self._p.check_space(config)

    def evaluate(self, runs: int | None = None, seed: int = 0) -> dict:
        """Test runs in the policy's own world, as ``srmr eval``: arrays
        ``reward``, ``stuck``, ``frozen`` (and ``success``)."""
        return self._p.evaluate(runs, seed)

    def __repr__(self):
        return repr(self._p)


def train(config=None, *, seed: int = 0, progress=False, every: int = 100, **keys) -> Policy:
    """Runs a learning trial with srmr's learners (GAPS, LLGAPS, IGAPS,
    distributed, Q-learning, Sarsa: the keys of a ``srmr train`` config,
    every one optional) and returns the policy, its ``curve`` attached.

    ``config`` is a dict of config keys or the path of a TOML config file;
    keywords override it. ``progress=True`` prints progress to stderr; a
    callable gets ``(episodes_done, total)`` every ``every`` episodes.
    """
    file = None
    table = {}
    if isinstance(config, dict):
        table.update(config)
    elif config is not None:
        path = os.fspath(config)
        with open(path, encoding="utf-8") as f:
            file = (path, f.read())
    table.update(keys)
    callback = progress
    if progress is True:
        def callback(done, total):
            print(f"\r{done}/{total} episodes", end="\n" if done == total else "", file=sys.stderr)
    elif progress is False:
        callback = None
    inner, curve = _srmr.train(table, seed, callback, every, file)
    return Policy(inner, curve)
