"""uavarena.replay: the CLI's page, byte for byte, and bad arguments (ValueError, no file)."""

import json
import re

import pytest

import uavarena


def embedded_episode(path):
    page = path.read_text()
    m = re.search(r'<script id="episode" type="application/json">(.*?)</script>', page, re.S)
    assert m, "no embedded episode"
    return json.loads(m.group(1))


def test_replay_writes_the_cli_page(cli, tmp_path):
    config = {"scenario.name": "jammer", "iot.count": 10}
    out = uavarena.replay(collector="greedy", jammer="chase", out=tmp_path / "py.html", seed=3,
                          config=config)
    assert out == str(tmp_path / "py.html")
    cli("replay", "--collector", "greedy", "--jammer", "chase", "--seed", "3",
        "--scenario.name=jammer", "--iot.count=10", "--out", str(tmp_path / "cli.html"),
        json_output=False)
    assert (tmp_path / "py.html").read_bytes() == (tmp_path / "cli.html").read_bytes()
    episode = embedded_episode(tmp_path / "py.html")
    result = uavarena.evaluate(collector="greedy", jammer="chase", episodes=1, seed=3, config=config)
    assert result["sr"] == (1.0 if episode["outcome"]["success"] else 0.0)
    assert len(episode["devices"]) == 10 and episode["scenario"]["has_jammer"]


def test_replay_refuses_bad_input_and_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="nosuchpolicy"):
        uavarena.replay(collector="nosuchpolicy", out=tmp_path / "a.html")
    with pytest.raises(ValueError, match="iot.count"):
        uavarena.replay(collector="greedy", out=tmp_path / "b.html", config={"iot.count": -1})
    assert list(tmp_path.iterdir()) == []
