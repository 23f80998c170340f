"""Policies, evaluate and h2h from Python (the CLI's figures), the NumPy export of a network,
and bad arguments (ValueError naming the key)."""

import os
import subprocess
import sys

import numpy as np
import pytest

import uavarena

V5 = "models/collector_single.pt"


def strip_binary(result):
    result["provenance"].pop("binary")  # the same commit; the name of the build may differ
    return result


def test_evaluate_gives_the_cli_figures(cli):
    config = {"scenario.name": "jammer", "iot.count": 10}
    py = uavarena.evaluate(collector="greedy", jammer="chase", episodes=40, seed=3, config=config)
    c = cli("eval", "--collector", "greedy", "--jammer", "chase", "--episodes", "40", "--seed", "3",
            "--scenario.name=jammer", "--iot.count=10", "--json")
    assert strip_binary(py) == strip_binary(c)
    assert 0 <= py["score"] <= 1 and py["episodes"] == 40


def test_h2h_gives_the_cli_matrix(cli):
    py = uavarena.h2h(["greedy", V5], ["chase", "none"], episodes=20, seed=4)
    c = cli("h2h", "--collectors", f"greedy,{V5}", "--jammers", "chase,none", "--episodes", "20",
            "--seed", "4", "--json")
    assert strip_binary(py) == strip_binary(c)


def numpy_q_values(weights, obs):
    """The exported network's forward pass with NumPy alone (docs/python.md)."""
    h = obs.astype(np.float64)
    i = 0
    while f"trunk{i}.weight" in weights:
        h = np.maximum(h @ weights[f"trunk{i}.weight"].T + weights[f"trunk{i}.bias"], 0)
        i += 1
    v = h @ weights["value.weight"].T + weights["value.bias"]
    a = h @ weights["advantage.weight"].T + weights["advantage.bias"]
    q = v + a - a.mean(axis=1, keepdims=True)
    offset = int(weights["legal_actions_offset"])
    if offset >= 0:
        legal = obs[:, offset : offset + q.shape[1]] > 0.5
        q = np.where(legal, q, -1e9)
    return q


def test_the_exported_network_gives_the_cpp_q_values(tmp_path):
    path = tmp_path / "v5.npz"
    uavarena.export_weights(V5, path)
    weights = dict(np.load(path))  # NumPy alone, no pickle
    assert weights["trunk0.weight"].shape == (256, 420)
    policy = uavarena.load_policy(V5)
    env = uavarena.VecEnv({"iot.count": 30}, num_worlds=16, layouts={"collector": policy})
    obs = env.reset(seed=9)
    rows = []
    for _ in range(10):  # states along greedy flights, not only first ones
        rows.append(obs["collector_0"])
        obs = env.step({"collector_0": policy.act(obs["collector_0"])})[0]
    batch = np.concatenate(rows)
    np.testing.assert_allclose(numpy_q_values(weights, batch), policy.q_values(batch), rtol=1e-5, atol=1e-5)
    assert not os.path.exists(str(path) + ".partial")


@pytest.mark.skipif(subprocess.run([sys.executable, "-c", "import torch"], capture_output=True).returncode != 0,
                    reason="python3-torch is not installed")
def test_the_torch_example_reproduces_the_cpp_q_values(tmp_path):
    out = subprocess.run([sys.executable, "python/examples/torch_q_network.py", V5, str(tmp_path / "v5.npz")],
                         capture_output=True, text=True, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    assert "max |torch - C++| / max(1, |Q|) =" in out.stdout


def test_scripted_policies_have_no_network():
    greedy = uavarena.load_policy("greedy")
    with pytest.raises(ValueError, match="scripted"):
        greedy.weights()
    assert greedy.act(np.zeros((3, greedy.obs_dim), dtype=np.float32)).shape == (3,)


@pytest.mark.parametrize(
    "make, named",
    [
        (lambda: uavarena.VecEnv({"iot.count": -3}), "iot.count"),
        (lambda: uavarena.VecEnv({"iot.cuont": 3}), "iot.cuont"),
        (lambda: uavarena.VecEnv({"channel.alpha": "nan"}), "channel.alpha"),
        (lambda: uavarena.VecEnv({"scenario.name": "moon"}), "scenario.name"),
        (lambda: uavarena.VecEnv({"iot.count": [1, 2]}), "iot.count"),
        (lambda: uavarena.VecEnv(num_worlds=0), "num_worlds"),
        (lambda: uavarena.VecEnv("no/such/file.ini"), "no/such/file.ini"),
        (lambda: uavarena.VecEnv(layouts={"collector": "no/such.pt"}), "no/such"),
        (lambda: uavarena.VecEnv(layouts={"pilot": "greedy"}), "layouts"),
        (lambda: uavarena.load_policy("no/such.pt"), "no/such"),
        (lambda: uavarena.load_policy("chase"), "chase"),
        (lambda: uavarena.load_policy("greedy", role="pilot"), "role"),
        (lambda: uavarena.evaluate(collector="greedy", episodes=-1), "episodes"),
        (lambda: uavarena.evaluate(collector="greedy", config={"iot.count": "x"}), "iot.count"),
        (lambda: uavarena.h2h(["greedy"], ["chase;guard"]), "jammers"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(make, named):
    with pytest.raises(ValueError) as e:
        make()
    assert named in str(e.value)


def test_bad_actions_raise_value_error():
    env = uavarena.VecEnv({"scenario.name": "jammer"}, num_worlds=2)
    env.reset(seed=1)
    ok = {n: env.action_space(n).sample() for n in env.agents}
    with pytest.raises(ValueError, match="jammer"):
        env.step({"collector_0": ok["collector_0"]})
    with pytest.raises(ValueError, match="outside"):
        env.step({**ok, "collector_0": np.array([0, 81])})
    with pytest.raises(ValueError, match="agent 'pilot'"):
        env.step({**ok, "pilot": ok["jammer"]})
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
