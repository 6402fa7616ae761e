"""The examples run, and the NumPy GAPS one learns to roll East."""

import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name, *args, monkeypatch):
    monkeypatch.setattr(sys, "argv", [name, *map(str, args)])
    module = runpy.run_path(str(EXAMPLES / name))
    return module["main"]()


def test_numpy_gaps_learns_to_roll_east(monkeypatch, tmp_path):
    out = tmp_path / "policy.json"
    reward = run("numpy_gaps.py", "--out", out, monkeypatch=monkeypatch)
    assert reward >= 8.0, f"test reward {reward:.2f}"
    assert out.exists()


def test_random_agents(monkeypatch, capsys):
    run("random_agents.py", "--episodes", 1, "--world", "step:height=1", monkeypatch=monkeypatch)
    assert "failed moves" in capsys.readouterr().out


def test_watch_writes_a_gif(monkeypatch, tmp_path):
    import srmr
    from PIL import Image

    policy = tmp_path / "p.json"
    srmr.train(modules=6, episodes=50, test={"steps": 12}).save(policy)
    gif = tmp_path / "run.gif"
    run("watch.py", policy, "--out", gif, monkeypatch=monkeypatch)
    assert Image.open(gif).n_frames == 13
