"""VecEnv: spaces and layouts, Gymnasium's step semantics with auto-reset, the same episodes as
the CLI, and reward terms checked from Python."""

import hashlib

import numpy as np
import pytest

import uavarena

JAMMER = {"scenario.name": "jammer", "iot.count": 20}


def test_agents_spaces_and_layout_blocks():
    env = uavarena.VecEnv(JAMMER, num_worlds=4)
    assert env.agents == ["collector_0", "jammer"]
    obs = env.reset(seed=1)
    for name in env.agents:
        space = env.observation_space(name)
        assert obs[name].shape == space.shape and obs[name].dtype == np.float32
        offset = 0  # blocks tile the observation in order
        for b in space.blocks:
            assert b["offset"] == offset and len(b["fields"]) == b["width"]
            offset += b["count"] * b["width"]
        assert offset == space.shape[1]
        a = env.action_space(name).sample()
        assert a.shape == (4,) and a.dtype == np.int32
        assert 0 <= a.min() and a.max() < env.action_space(name).n
    devices = env.observation_space("collector_0").block("devices")
    assert devices["count"] == 40 and devices["fields"][:3] == ["mask", "px", "py"]
    masks = obs["collector_0"][:, devices["offset"] :: devices["width"]][:, : devices["count"]]
    assert (masks.sum(axis=1) == 20).all()  # 20 devices fill 20 of the 40 slots
    single = uavarena.VecEnv({"collector.count": 1}, num_worlds=2)
    assert single.agents == ["collector_0"]


def test_copies_are_independent_and_views_are_read_only():
    env = uavarena.VecEnv(JAMMER, num_worlds=2)
    first = env.reset(seed=3)["collector_0"]
    actions = {n: env.action_space(n).sample() for n in env.agents}
    second = env.step(actions)[0]["collector_0"]
    assert not np.array_equal(first, second)  # a copy keeps its step's values
    views = uavarena.VecEnv(JAMMER, num_worlds=2, copy=False)
    obs = views.reset(seed=3)["collector_0"]
    np.testing.assert_array_equal(obs, first)
    with pytest.raises(ValueError):
        obs[0, 0] = 1.0  # read-only: the buffer is the simulator's


def run_until(env, seed, policies, episodes):
    """Steps `env` from reset(seed) with `policies` (agent -> Policy) until episodes
    0..episodes-1 finished; returns their metrics by episode number."""
    obs = env.reset(seed=seed)
    done = {}
    while len([e for e in done if e < episodes]) < episodes:
        actions = {n: policies[n].act(obs[n]) for n in env.agents}
        obs, rewards, terminated, truncated, infos = env.step(actions)
        info = infos["collector_0"]
        if "episode" in info:
            ended = np.flatnonzero(info["_episode"])
            for w in ended:
                e = int(info["episode"]["episode"][w])
                done[e] = {k: v[w] for k, v in info["episode"].items()}
                assert terminated["collector_0"][w] or truncated["collector_0"][w]
    return done


def test_the_same_seed_gives_the_same_episodes_as_the_cli(cli, tmp_path):
    # eval seeds its players as the CLI's mixtures do: entry k of --collector gets seed + 1000 (k + 1),
    # of --jammer seed + 7 + 1000 (k + 1).
    seed, episodes = 7, 24
    env = uavarena.VecEnv(JAMMER, num_worlds=16)
    policies = {
        "collector_0": uavarena.load_policy("greedy", config=JAMMER, seed=seed + 1000),
        "jammer": uavarena.load_policy("chase", role="jammer", config=JAMMER, seed=seed + 7 + 1000),
    }
    done = run_until(env, seed, policies, episodes)
    def g(x):  # core/text.h's round_trip_text
        if x == int(x) and abs(x) < 1e15:
            return "%.0f" % x
        for digits in range(1, 18):
            text = "%.*g" % (digits, x)
            if float(text) == x:
                break
        return text

    rows = []
    for e in range(episodes):
        m = done[e]
        rows.append(",".join([str(e), str(int(m["seed"]))] +
                             [str(int(m[k])) for k in ("success", "collision", "obstacle", "timed_out")] +
                             [g(m["bits_collected"]), g(m["bits_available"]), g(m["mission_score"]),
                              g(m["path_length_m"]), str(int(m["steps"])), g(m["mean_sinr_db"])]))
    python_hash = hashlib.sha256("\n".join(rows).encode()).hexdigest()
    csv = tmp_path / "episodes.csv"
    cli("eval", "--scenario.name=jammer", "--iot.count=20", "--collector", "greedy", "--jammer", "chase",
        "--episodes", str(episodes), "--seed", str(seed), "--episodes-csv", str(csv), "--json")
    lines = csv.read_text().strip().split("\n")[1:]
    assert hashlib.sha256("\n".join(lines).encode()).hexdigest() == python_hash
    assert sum(done[e]["success"] for e in range(episodes)) > 0  # the episodes did something


def test_auto_reset_numbers_the_next_episode_and_keeps_the_final_observation():
    config = {"world.deadline_s": 20, "iot.count": 5}  # every episode times out within 20 s
    env = uavarena.VecEnv(config, num_worlds=3)
    obs = env.reset(seed=5)
    hover = uavarena.load_policy("hover", config=config)
    seen = 0
    for _ in range(100):
        previous = obs["collector_0"]
        obs, rewards, terminated, truncated, infos = env.step({"collector_0": hover.act(previous)})
        info = infos["collector_0"]
        if "episode" not in info:
            assert not terminated["collector_0"].any() and not truncated["collector_0"].any()
            continue
        for w in np.flatnonzero(info["_episode"]):
            e = int(info["episode"]["episode"][w])
            assert e % 3 == w and info["episode"]["timed_out"][w]
            assert terminated["collector_0"][w]  # time is in the state: the deadline terminates
            assert info["_final_observation"][w]
            # The new episode's first observation is returned; the last one is in the info.
            assert not np.array_equal(info["final_observation"][w], obs["collector_0"][w])
            seen += 1
    assert seen >= 6  # two episodes per world at least


def potential(obs, space):
    """Phi = -(distance to the nearest device with data left, else to the goal) / L, from the
    observation: device slots are active-first and nearest-first, positions / (L/2), the goal
    distance / L (docs/model.md)."""
    devices = space.block("devices")
    first = obs[:, devices["offset"] : devices["offset"] + devices["width"]]
    fields = devices["fields"]
    has = (first[:, fields.index("mask")] > 0.5) & (first[:, fields.index("active")] > 0.5)
    device_distance = 0.5 * np.hypot(first[:, fields.index("px")], first[:, fields.index("py")])
    goal_distance = obs[:, space.block("self")["offset"]]  # self.goal_distance
    return -np.where(has, device_distance, goal_distance)


def test_reward_is_the_sum_of_its_terms_and_the_shaping_term_is_potential_based():
    config = {"reward.shaping": 5, "reward.shaping_gamma": 0.99, "iot.count": 10}
    env = uavarena.VecEnv(config, num_worlds=8)
    names = env.reward_terms("collector_0")
    shaping = names.index("shaping")
    space = env.observation_space("collector_0")
    greedy = uavarena.load_policy("greedy", config=config)
    obs = env.reset(seed=11)
    checked = 0
    for _ in range(300):
        before = obs["collector_0"]
        obs, rewards, terminated, truncated, infos = env.step({"collector_0": greedy.act(before)})
        terms = infos["collector_0"]["reward_terms"]
        np.testing.assert_allclose(terms.sum(axis=1), rewards["collector_0"], atol=1e-4)
        going_on = ~(terminated["collector_0"] | truncated["collector_0"])
        expected = 5 * (0.99 * potential(obs["collector_0"], space) - potential(before, space))
        np.testing.assert_allclose(terms[going_on, shaping], expected[going_on], atol=1e-5)
        checked += int(going_on.sum())
    assert checked > 1000


def test_policy_acts_in_its_own_layout_and_only_legally():
    policy = uavarena.load_policy("models/collector_single.pt")
    env = uavarena.VecEnv(JAMMER, num_worlds=8, layouts={"collector": policy})
    obs = env.reset(seed=2)
    assert env.observation_space("collector_0").shape[1] == policy.obs_dim
    legal = env.observation_space("collector_0").slice("legal_actions")
    for _ in range(20):
        a = policy.act(obs["collector_0"])
        assert a.shape == (8,) and a.dtype == np.int32
        assert (obs["collector_0"][:, legal][np.arange(8), a] > 0.5).all()
        obs = env.step({"collector_0": a, "jammer": env.action_space("jammer").sample()})[0]
    plain = uavarena.VecEnv(JAMMER, num_worlds=2)
    with pytest.raises(ValueError, match="layouts"):
        policy.act(plain.reset(seed=1)["collector_0"])  # another layout: named, not misread


def test_a_swarm_is_one_agent_per_collector_each_with_its_own_view():
    config = {"scenario.name": "swarm", "collector.count": 3, "iot.count": 12}
    env = uavarena.VecEnv(config, num_worlds=4)
    agents = ["collector_0", "collector_1", "collector_2"]
    assert env.agents == agents  # the jammer scenario adds "jammer" (first test)
    greedy = uavarena.load_policy("greedy", config=config)
    obs = env.reset(seed=4)
    assert not np.array_equal(obs["collector_0"], obs["collector_1"])
    landed_early = 0
    for _ in range(400):
        obs, rewards, terminated, truncated, infos = env.step({n: greedy.act(obs[n]) for n in agents})
        live = np.stack([infos[n]["live"] for n in agents])
        ended = infos["collector_0"].get("_episode", np.zeros(4, dtype=bool))
        for k, n in enumerate(agents):
            # Stopped flying while its world goes on: no reward until the episode ends.
            idle = ~live[k] & ~ended & ~terminated[n]
            assert (rewards[n][idle] == 0).all()
        landed_early += int((~live & live.any(axis=0)).sum())
    assert landed_early > 0  # some collector finished before the others of its world
