"""Steps a trained collector against the scripted chasing jammer from Python, then evaluates it
and the scripted evade on the same episodes with the CLI's figures (95% intervals)."""
import numpy as np

import uavarena  # PYTHONPATH=build/python; run from the repository root

CONFIG = {"scenario.name": "jammer", "iot.count": 20}
collector = uavarena.load_policy("models/collector_jammer_aware.pt", config=CONFIG)
# The collector's rows in its own layout; the environment flies the jammer (chase) itself.
env = uavarena.VecEnv(CONFIG, num_worlds=16, layouts={"collector": collector},
                      opponents={"jammer": "chase"})
obs = env.reset(seed=1)
scores = []
while len(scores) < 32:  # worlds whose episode ends start the next one in the same step
    obs, rewards, terminated, truncated, infos = env.step(
        {"collector_0": collector.act(obs["collector_0"])})
    info = infos["collector_0"]
    if "episode" in info:
        scores += list(info["episode"]["mission_score"][info["_episode"]])
print(f"stepped 32 episodes: mean mission score {np.mean(scores[:32]):.3f}")

for name in ("models/collector_jammer_aware.pt", "evade"):
    r = uavarena.evaluate(collector=name, jammer="chase", episodes=200, seed=1, config=CONFIG)
    lo, hi = r["score_ci"]
    print(f"{name} against chase: mission score {r['score']:.3f} [{lo:.3f}, {hi:.3f}], "
          f"SR {r['sr']:.3f} (200 episodes, 95% intervals)")
