"""A checkpoint's fixed keys (its observation layout and action set) are never ignored silently
from Python: rows written in another layout of the same width are refused, a layout policy's
keys are adopted and shown, and a config that asks for other values is refused as the CLI
refuses it."""

import numpy as np
import pytest

import uavarena

JAMMER_PT = "models/jammer.pt"  # trained with obs.jammer_action_mask_horizon_s = 3
FIXED_PT = "models/collector_fixed.pt"  # trained with collector.airframe = fixed
JAMMER = {"scenario.name": "jammer", "iot.count": 20}


def test_the_jammer_checkpoint_fixes_its_three_second_flags():
    jammer = uavarena.load_policy(JAMMER_PT, role="jammer", config=JAMMER)
    assert jammer.fixed_keys["obs.jammer_action_mask_horizon_s"] == "3"
    assert jammer.fixed_keys["obs.jammer_action_mask"] == "traffic"


def test_rows_of_the_config_layout_are_refused_naming_the_horizon():
    # The case: the same row width, 0 s flags instead of 3 s ones.
    jammer = uavarena.load_policy(JAMMER_PT, role="jammer", config=JAMMER)
    env = uavarena.VecEnv(JAMMER, num_worlds=4)
    obs = env.reset(seed=5)
    assert obs["jammer"].shape[1] == jammer.obs_dim  # the width alone cannot tell
    with pytest.raises(ValueError, match=r"obs\.jammer_action_mask_horizon_s = 3.*written with "
                                         r"obs\.jammer_action_mask_horizon_s = 0"):
        jammer.act(obs["jammer"])
    with pytest.raises(ValueError, match="layouts=\\{'jammer': policy\\}"):
        jammer.act(obs["jammer"][:2])  # a slice keeps how its rows were written
    with pytest.raises(ValueError, match="horizon"):
        jammer.q_values(obs["jammer"])


def test_a_layout_policy_is_adopted_and_its_keys_shown():
    jammer = uavarena.load_policy(JAMMER_PT, role="jammer", config=JAMMER)
    env = uavarena.VecEnv(JAMMER, num_worlds=4, layouts={"jammer": jammer})
    obs = env.reset(seed=5)
    actions = jammer.act(obs["jammer"])
    assert actions.shape == (4,)
    assert "#   obs.jammer_action_mask_horizon_s = 3" in env.config_ini
    # The same flights written in the config's layout differ: 0 s flags, not 3 s ones.
    plain = uavarena.VecEnv(JAMMER, num_worlds=4)
    plain_obs = plain.reset(seed=5)
    rng = np.random.default_rng(0)
    differing = 0
    for _ in range(60):
        actions = {"collector_0": rng.integers(0, env.action_space("collector_0").n, 4, dtype=np.int32),
                   "jammer": rng.integers(0, env.action_space("jammer").n, 4, dtype=np.int32)}
        obs = env.step(actions)[0]
        plain_obs = plain.step(actions)[0]
        differing += int((np.asarray(obs["jammer"]) != np.asarray(plain_obs["jammer"])).any(axis=1).sum())
    assert differing > 0


def test_an_asked_conflict_is_refused_as_the_cli_refuses_it(cli):
    asks = {**JAMMER, "obs.jammer_action_mask_horizon_s": 1}
    message = "config key 'obs.jammer_action_mask_horizon_s': models/jammer.pt was trained with"
    with pytest.raises(ValueError, match=message):
        uavarena.VecEnv(asks, num_worlds=2, layouts={"jammer": JAMMER_PT})
    with pytest.raises(ValueError, match=message):
        uavarena.load_policy(JAMMER_PT, role="jammer", config=asks)


def test_another_action_set_is_refused_at_act():
    fixed_wing = {"collector.airframe": "fixed", "obs.action_mask": "traffic",
                  "obs.action_mask_horizon_s": 3}
    policy = uavarena.load_policy(FIXED_PT, config=fixed_wing)
    rotary = uavarena.VecEnv({"obs.action_mask": "traffic", "obs.action_mask_horizon_s": 3},
                             num_worlds=2)
    with pytest.raises(ValueError, match=r"collector\.airframe = fixed.*\(its action set\)"):
        policy.act(rotary.reset(seed=1)["collector_0"])
    with pytest.raises(ValueError, match=r"collector\.airframe = fixed"):
        uavarena.VecEnv({"obs.action_mask": "traffic"}, num_worlds=2, layouts={"collector": policy})
    ok = uavarena.VecEnv(fixed_wing, num_worlds=2, layouts={"collector": policy})
    assert policy.act(ok.reset(seed=1)["collector_0"]).shape == (2,)


def test_the_stepped_jammer_gives_the_cli_figures(cli):
    # With its own layout, the checkpoint flies the episodes eval flies (seeds as the CLI's
    # mixtures give them: collector entry 0 seed + 1000, jammer entry 0 seed + 7 + 1000).
    seed, episodes = 11, 16
    collector = uavarena.load_policy("greedy", config=JAMMER, seed=seed + 1000)
    jammer = uavarena.load_policy(JAMMER_PT, role="jammer", config=JAMMER, seed=seed + 7 + 1000)
    env = uavarena.VecEnv(JAMMER, num_worlds=16, layouts={"jammer": jammer})
    obs, done = env.reset(seed=seed), {}
    while len(done) < episodes:
        obs, _, _, _, infos = env.step({"collector_0": collector.act(obs["collector_0"]),
                                        "jammer": jammer.act(obs["jammer"])})
        info = infos["collector_0"]
        if "episode" in info:
            for w in np.flatnonzero(info["_episode"]):
                e = int(info["episode"]["episode"][w])
                if e < episodes:
                    done[e] = float(info["episode"]["mission_score"][w])
    c = cli("eval", "--collector", "greedy", "--jammer", JAMMER_PT, "--episodes", str(episodes),
            "--seed", str(seed), "--scenario.name=jammer", "--iot.count=20", "--json")
    assert np.mean(list(done.values())) == pytest.approx(c["score"], abs=1e-9)


def test_the_quickstart_steps_a_policy_and_prints_rounded_intervals():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "python/examples/quickstart.py"], capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("stepped 32 episodes: mean mission score ")
    assert len(lines) == 3 and all("95% intervals" in line for line in lines[1:])
    for line in lines[1:]:  # three decimals, never a raw float
        interval = line[line.index("[") + 1:line.index("]")]
        assert all(len(x.strip().split(".")[1]) == 3 for x in interval.split(",")), line
    assert out.stderr == ""  # in-process commands print no progress unless asked


def test_an_environment_can_fly_the_jammer_itself():
    env = uavarena.VecEnv(JAMMER, num_worlds=2, opponents={"jammer": "chase"})
    assert env.agents == ["collector_0"]
    obs = env.reset(seed=2)
    for _ in range(5):
        obs = env.step({"collector_0": env.action_space("collector_0").sample()})[0]
    with pytest.raises(ValueError, match="agent 'jammer'"):
        env.step({"collector_0": env.action_space("collector_0").sample(), "jammer": np.zeros(2)})
    with pytest.raises(ValueError, match="no jammer"):
        uavarena.VecEnv({"iot.count": 5}, num_worlds=2, opponents={"jammer": "chase"})
