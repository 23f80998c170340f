"""Rebuilds a uavarena D3QN network in PyTorch from its NumPy export and checks its Q-values
against the C++ network's on states of the arena.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/torch_q_network.py \
        models/collector_single.pt /tmp/v5.npz
"""

import sys

import numpy as np
import torch

import uavarena


class DuelingQNetwork(torch.nn.Module):
    """uavarena's QNetwork (players/d3qn.h): ReLU trunk, value and advantage heads,
    Q = V + A - mean(A), illegal actions (flag <= 0.5) at -1e9."""

    def __init__(self, weights):
        super().__init__()
        sizes = []
        while f"trunk{len(sizes)}.weight" in weights:
            sizes.append(weights[f"trunk{len(sizes)}.weight"].shape)
        self.trunk = torch.nn.ModuleList(torch.nn.Linear(i, o) for o, i in sizes)
        self.value = torch.nn.Linear(sizes[-1][0], 1)
        self.advantage = torch.nn.Linear(sizes[-1][0], weights["advantage.weight"].shape[0])
        self.legal_offset = int(weights["legal_actions_offset"])
        with torch.no_grad():
            layers = [(f"trunk{i}", layer) for i, layer in enumerate(self.trunk)]
            for name, layer in layers + [("value", self.value), ("advantage", self.advantage)]:
                layer.weight.copy_(torch.from_numpy(weights[f"{name}.weight"]))
                layer.bias.copy_(torch.from_numpy(weights[f"{name}.bias"]))

    def forward(self, obs):
        h = obs
        for layer in self.trunk:
            h = torch.relu(layer(h))
        a = self.advantage(h)
        q = self.value(h) + a - a.mean(dim=1, keepdim=True)
        if self.legal_offset >= 0:
            legal = obs[:, self.legal_offset : self.legal_offset + q.shape[1]] > 0.5
            q = q.masked_fill(~legal, -1e9)
        return q


def main(checkpoint, export_path):
    uavarena.export_weights(checkpoint, export_path)
    net = DuelingQNetwork(dict(np.load(export_path)))
    policy = uavarena.load_policy(checkpoint)
    env = uavarena.VecEnv({"iot.count": 20}, num_worlds=32, layouts={"collector": policy})
    obs = env.reset(seed=3)["collector_0"]
    worst = 0.0  # |torch - C++| relative to max(1, |Q|): float32 sums in another order
    for _ in range(20):
        with torch.no_grad():
            q_torch = net(torch.from_numpy(obs)).numpy()
        q_cpp = policy.q_values(obs)
        worst = max(worst, float((np.abs(q_torch - q_cpp) / np.maximum(1, np.abs(q_cpp))).max()))
        obs = env.step({"collector_0": policy.act(obs)})[0]["collector_0"]
    print(f"max |torch - C++| / max(1, |Q|) = {worst:.3g} over 640 states")
    return 0 if worst <= 1e-5 else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
