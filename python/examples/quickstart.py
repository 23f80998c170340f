import uavarena  # PYTHONPATH=build/python; run from the repository root

env = uavarena.VecEnv({"scenario.name": "jammer", "iot.count": 20}, num_worlds=16)
obs = env.reset(seed=1)
for _ in range(200):  # random actions; worlds whose episode ends start the next one
    actions = {name: env.action_space(name).sample() for name in env.agents}
    obs, rewards, terminated, truncated, infos = env.step(actions)
result = uavarena.evaluate(collector="models/collector_single.pt", jammer="chase", episodes=100,
                           seed=1, config={"scenario.name": "jammer", "iot.count": 20})
print(f"v5 against chase: score {result['score']:.3f} {result['score_ci']}")
