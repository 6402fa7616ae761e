"""PettingZoo's own checks of both environments, in several worlds."""

import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
)

import srmr

CONFIGS = [
    {},
    {"modules": 6, "observation": "extended", "support": "one-hop", "prescreen": True},
    {"modules": 9, "world": "step:height=1", "observation": "moore-blocked", "order": "random"},
    {"modules": 4, "mode": "distributed", "task": "goal:x=8,y=0", "action_mask": "allowed", "rewards": "episode"},
]


@pytest.mark.parametrize("config", CONFIGS)
def test_api(config):
    api_test(srmr.env(**config), num_cycles=60)


@pytest.mark.parametrize("config", CONFIGS)
def test_parallel_api(config):
    parallel_api_test(srmr.parallel_env(**config), num_cycles=60)


@pytest.mark.parametrize("config", CONFIGS[:2])
def test_seed(config):
    seed_test(lambda: srmr.env(**config), num_cycles=60)
    parallel_seed_test(lambda: srmr.parallel_env(**config), num_cycles=60)


def test_max_cycles():
    max_cycles_test(srmr)


def test_render():
    render_test(lambda render_mode: srmr.env(modules=6, render_mode=render_mode))


def test_spaces_are_the_same_objects():
    e = srmr.env()
    a = e.possible_agents[3]
    assert e.observation_space(a) is e.observation_space(a)
    assert e.action_space(a) is e.action_space(a)
    assert e.possible_agents == [f"module_{i}" for i in range(15)]
