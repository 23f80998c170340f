"""uavarena from Python: the C++ arena's vectorised worlds, its policies and its evaluations.

    import uavarena                     # PYTHONPATH=build/python
    env = uavarena.VecEnv({"scenario.name": "jammer", "iot.count": 20}, num_worlds=16)
    obs = env.reset(seed=1)             # dict: agent name -> float32 array (num_worlds, obs_dim)
    actions = {name: env.action_space(name).sample() for name in env.agents}
    obs, rewards, terminated, truncated, infos = env.step(actions)
    policy = uavarena.load_policy("models/collector_single.pt")
    result = uavarena.evaluate(collector="greedy", jammer="chase", episodes=100, seed=1,
                               config={"scenario.name": "jammer"})   # eval --json, as a dict

Config keys are the CLI's (`uavarena eval --help` lists them), given as a dict or as the path of
an INI file, and are checked as the CLI checks them: a bad key or value raises ValueError naming
it. The semantics are Gymnasium's and PettingZoo's (parallel API), vectorised as EnvPool does:
docs/python.md.
"""

import json
import os
import secrets

import numpy as np

from . import _uavarena as _core

__all__ = [
    "VecEnv",
    "Box",
    "Discrete",
    "Policy",
    "Observations",
    "load_policy",
    "evaluate",
    "h2h",
    "replay",
    "export_weights",
]


def _value_text(key, value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return str(value)
    if isinstance(value, (list, tuple)):
        return ",".join(_value_text(key, v) for v in value)
    raise ValueError(f"config key '{key}': cannot use a {type(value).__name__} as its value")


def _config_args(config):
    """The CLI flags of a config: a dict of keys, an INI path, or None (the defaults)."""
    if config is None:
        return []
    if isinstance(config, (str, os.PathLike)):
        return ["--config", os.fspath(config)]
    if isinstance(config, dict):
        args = []
        for key, value in config.items():
            if not isinstance(key, str) or not key:
                raise ValueError(f"config: keys are strings like 'iot.count' (got {key!r})")
            args.append(f"--{key}={_value_text(key, value)}")
        return args
    raise ValueError("config: a dict of config keys or the path of an INI file")


class Box:
    """Observation space of one agent over all worlds: float32 arrays (num_worlds, obs_dim).

    `blocks` lists the layout's named blocks (name, offset, count, width, fields), as
    docs/model.md, "Observation", describes them; `block(name)` gives one and `slice(name)` its
    columns. Flags (fields mask, legal, active, associated) lie in [0, 1]; the other fields are
    normalised by the constants of docs/model.md but not clipped, so their bounds are infinite.
    """

    def __init__(self, num_worlds, blocks):
        self.blocks = [dict(b) for b in blocks]
        obs_dim = sum(b["count"] * b["width"] for b in self.blocks)
        self.shape = (num_worlds, obs_dim)
        self.dtype = np.dtype(np.float32)
        self.low = np.full(obs_dim, -np.inf, dtype=np.float32)
        self.high = np.full(obs_dim, np.inf, dtype=np.float32)
        for b in self.blocks:
            for f, field in enumerate(b["fields"]):
                if field in ("mask", "legal", "active", "associated"):
                    cols = b["offset"] + f + b["width"] * np.arange(b["count"])
                    self.low[cols], self.high[cols] = 0.0, 1.0

    def block(self, name):
        for b in self.blocks:
            if b["name"] == name:
                return b
        raise ValueError(f"block '{name}': the layout has {[b['name'] for b in self.blocks]}")

    def slice(self, name):
        b = self.block(name)
        return slice(b["offset"], b["offset"] + b["count"] * b["width"])

    def __repr__(self):
        return f"Box(shape={self.shape}, blocks={[b['name'] for b in self.blocks]})"


class Discrete:
    """Action space of one agent over all worlds: int32 arrays (num_worlds,) in 0..n-1."""

    def __init__(self, num_worlds, n, seed=None):
        self.n = n
        self.shape = (num_worlds,)
        self.dtype = np.dtype(np.int32)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        return self._rng.integers(0, self.n, size=self.shape, dtype=np.int32)

    def __repr__(self):
        return f"Discrete(n={self.n}, shape={self.shape})"


class Observations(np.ndarray):
    """A float32 array of observations that knows how it was written: `written_keys` maps each
    key a checkpoint may fix (its layout's and its action set's) to the value the environment
    used. Policy.act compares them with the checkpoint's, so that rows of another layout of
    the same width (other flags, another horizon) are refused instead of read silently.
    Slices, copies and arithmetic keep them; a plain array is checked by its width only."""

    def __new__(cls, array, written_keys):
        obs = np.asarray(array).view(cls)
        obs.written_keys = written_keys
        return obs

    def __array_finalize__(self, obj):
        self.written_keys = getattr(obj, "written_keys", None)


class Policy:
    """A scripted policy or a D3QN checkpoint, acting on batches of one role's observations."""

    def __init__(self, core):
        self._core = core
        self.fixed_keys = dict(core.fixed_keys)

    def _check_written(self, obs):
        written = getattr(obs, "written_keys", None)
        if not written:
            return
        for key, trained in self.fixed_keys.items():
            if key in written and written[key] != trained:
                what = "observation layout" if key.startswith("obs.") else "action set"
                raise ValueError(
                    f"observations: {self.name} was trained with {key} = {trained} and fixes it "
                    f"(its {what}); these rows were written with {key} = {written[key]}. Build "
                    f"the environment with layouts={{'{self.role}': policy}}, or with "
                    f"{key}={trained} in its config")

    name = property(lambda self: self._core.name)
    role = property(lambda self: self._core.role)
    obs_dim = property(lambda self: self._core.obs_dim)
    blocks = property(lambda self: self._core.blocks)

    def act(self, obs):
        """Greedy actions, int32 (rows,), for observations (rows, obs_dim) in this policy's layout.
        Rows from a VecEnv written in another layout or action set raise ValueError."""
        self._check_written(obs)
        return self._core.act(np.asarray(obs))

    def q_values(self, obs):
        """A network's Q-values (rows, num_actions), illegal actions at -1e9 (ValueError if scripted)."""
        self._check_written(obs)
        return self._core.q_values(np.asarray(obs))

    def weights(self):
        """A network's parameters by name: trunk0.weight, trunk0.bias, ..., value.*, advantage.*."""
        return self._core.weights()

    def sidecar(self):
        """A network's sidecar (the checkpoint's JSON: layout, action set, training config)."""
        return json.loads(self._core.sidecar())

    def __repr__(self):
        return f"Policy({self.name!r}, role={self.role!r}, obs_dim={self.obs_dim})"


def load_policy(name_or_path, role="collector", config=None, seed=1):
    """A scripted name (greedy, evade, planner, chase, guard, intercept, random, hover) or a
    checkpoint path, checked for `role` in the scenario of `config` as the CLI checks it. A
    checkpoint reads its own layout; a scripted policy reads the layout of `config`."""
    if config is None and role == "jammer":
        config = {"scenario.name": "jammer"}  # a jammer plays only there
    return Policy(_core.Policy(os.fspath(name_or_path), role, _config_args(config), seed))


def _layout_policy(role, value, config):
    if isinstance(value, Policy):
        return value._core
    if isinstance(value, (str, os.PathLike)):
        return _core.Policy(os.fspath(value), role, _config_args(config), 1)
    raise ValueError(f"layouts['{role}']: a Policy or a checkpoint path (got {value!r})")


class VecEnv:
    """`num_worlds` worlds of one scenario, stepped together in C++ (PettingZoo's parallel API,
    vectorised: every value is an array over the worlds).

    Agents: collector_0 .. collector_{K-1}, and jammer in the jammer scenario. reset(seed)
    starts episodes 0..num_worlds-1 of that seed (episode e has the seed the CLI gives episode
    e of `--seed seed`); a world whose episode ends starts its next one in the same step
    (auto-reset), as the C++ training loop does: the observation returned is the new
    episode's first, and infos[agent]["final_observation"] (where infos[agent]
    ["_final_observation"]) holds the last one, with the finished episode's metrics in
    infos[agent]["episode"] (where infos[agent]["_episode"]).

    layouts: {"collector": policy or checkpoint path, "jammer": ...} (keys are roles, not agent
    names) writes that role's observations in the policy's layout (a checkpoint's own), so that
    policy.act(obs[agent]) works; by default each role reads the layout of `config`. The
    observations are Observations arrays that carry the keys they were written with: a
    checkpoint asked to act on rows of another layout (say 0 s jammer flags for a jammer trained
    with 3 s ones) raises ValueError naming the key, as the CLI refuses such a mismatch.

    copy=True returns arrays of their own; copy=False returns read-only views of the C++
    buffers (no copy at all), valid until the next step() or reset().

    opponents: {"jammer": policy, scripted name or checkpoint path} lets the environment fly
    the jammer itself: "jammer" leaves env.agents, and step() takes the collectors' actions
    alone (as `evaluate` plays its default chase). Without it, the jammer is an agent.
    """

    def __init__(self, config=None, num_worlds=16, threads=1, layouts=None, copy=True, opponents=None):
        layouts = dict(layouts or {})
        for key in layouts:
            if key not in ("collector", "jammer"):
                raise ValueError(f"layouts: keys are the roles 'collector' and 'jammer', not agent "
                                 f"names (got {key!r})")
        opponents = dict(opponents or {})
        for key in opponents:
            if key != "jammer":
                raise ValueError(f"opponents: the environment can play the 'jammer' only (got {key!r})")
        if "jammer" in opponents:
            # The opponent writes and reads its own layout, as a layout policy does.
            opponent = opponents["jammer"]
            if not isinstance(opponent, Policy):
                opponent = load_policy(opponent, role="jammer", config=config)
            layouts.setdefault("jammer", opponent)
            opponents["jammer"] = opponent
        collector = _layout_policy("collector", layouts["collector"], config) if "collector" in layouts else None
        jammer = _layout_policy("jammer", layouts["jammer"], config) if "jammer" in layouts else None
        self._core = _core.VecWorld(_config_args(config), int(num_worlds), int(threads), collector, jammer)
        self._copy = bool(copy)
        self.num_worlds = self._core.num_worlds
        k = self._core.collectors_per_world
        if opponents and not self._core.has_jammer:
            raise ValueError("opponents: the scenario has no jammer (use scenario.name=jammer)")
        self._opponents = opponents
        all_agents = [f"collector_{i}" for i in range(k)] + (["jammer"] if self._core.has_jammer else [])
        self.agents = [a for a in all_agents if a not in opponents]
        self.possible_agents = list(self.agents)
        self._index = {name: (i if name != "jammer" else -1) for i, name in enumerate(all_agents)}
        self._views = {name: self._core.views(self._index[name]) for name in all_agents}
        self._spaces = {}
        for name in self.agents:
            role = self._role(name)
            self._spaces[name] = (
                Box(self.num_worlds, self._core.blocks(role)),
                Discrete(self.num_worlds, self._core.num_actions(role)),
            )
        self._collector_actions = np.zeros((self.num_worlds, k), dtype=np.int32)
        self._written = {role: dict(self._core.written_keys(role)) for role in ("collector", "jammer")}

    @staticmethod
    def _role(name):
        return "jammer" if name == "jammer" else "collector"

    def _agent(self, name):
        if name not in self.agents:
            raise ValueError(f"agent '{name}': this environment's agents are {self.agents}")
        return name

    def observation_space(self, agent):
        return self._spaces[self._agent(agent)][0]

    def action_space(self, agent):
        return self._spaces[self._agent(agent)][1]

    def reward_terms(self, agent):
        """Names of the columns of infos[agent]["reward_terms"] (docs/model.md, "Rewards")."""
        role = self._role(self._agent(agent))
        return _core.jammer_term_names() if role == "jammer" else _core.collector_term_names()

    @property
    def config_ini(self):
        """The resolved scenario as an INI file (what --config takes)."""
        return self._core.config_ini

    def _out(self, array):
        return np.array(array) if self._copy else array

    def _obs(self, name, key="obs"):
        return Observations(self._out(self._views[name][key]), self._written[self._role(name)])

    def reset(self, seed=None):
        """Starts episodes 0..num_worlds-1 of `seed` (None: a random one). Returns the observations."""
        if seed is None:
            seed = secrets.randbits(64)
        if not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
            raise ValueError(f"seed: an unsigned 64-bit integer (got {seed!r})")
        self._core.reset(int(seed))
        return {name: self._obs(name) for name in self.agents}

    def step(self, actions):
        """actions: agent name -> int array (num_worlds,). Returns obs, rewards, terminated,
        truncated, infos, each a dict keyed by agent. An agent's action is ignored in worlds
        where it is no longer live (infos[agent]["live"] of the previous step)."""
        missing = [name for name in self.agents if name not in actions]
        if missing:
            raise ValueError(f"actions: no action for {missing} (agents: {self.agents})")
        for name in actions:
            self._agent(name)
        for name in self.agents:
            if name != "jammer":
                self._collector_actions[:, self._index[name]] = actions[name]
        jammer_actions = actions.get("jammer")
        if "jammer" in self._opponents:  # the environment's own jammer acts on its current rows
            jammer_actions = self._opponents["jammer"].act(
                Observations(self._views["jammer"]["obs"], self._written["jammer"]))
        finished = self._core.step(self._collector_actions, jammer_actions)
        obs, rewards, terminated, truncated, infos = {}, {}, {}, {}, {}
        episodes = self._finished_episodes() if finished else None
        for name in self.agents:
            v = self._views[name]
            obs[name] = self._obs(name)
            rewards[name] = self._out(v["reward"])
            terminated[name] = self._out(v["terminated"])
            truncated[name] = self._out(v["truncated"])
            info = {"live": self._out(v["live"]), "reward_terms": self._out(v["reward_terms"])}
            if episodes is not None:
                mask, metrics = episodes
                info["final_observation"] = self._obs(name, "final_obs")
                info["_final_observation"] = mask
                info["episode"] = metrics
                info["_episode"] = mask
            infos[name] = info
        return obs, rewards, terminated, truncated, infos

    def _finished_episodes(self):
        """Worlds whose episode ended in the last step, and that episode's metrics by world."""
        done = self._core.finished()
        mask = np.zeros(self.num_worlds, dtype=bool)
        metrics = {}
        for e in done:
            w = e["world"]
            mask[w] = True
            for key, value in e.items():
                if key == "world":
                    continue
                if key not in metrics:
                    dtype = np.uint64 if key == "seed" else type(value)
                    metrics[key] = np.zeros(self.num_worlds, dtype=dtype)
                metrics[key][w] = value
        return mask, metrics


def _run_json(command, args, progress=False):
    return json.loads(_core.run_command(command, args + ["--json"], progress))


def _players_arg(value):
    if isinstance(value, (list, tuple)):
        return ",".join(os.fspath(v) for v in value)
    return os.fspath(value)


def evaluate(collector, jammer=None, episodes=1000, seed=1, config=None, worlds=16, threads=1,
             progress=False):
    """`uavarena eval --json` in-process: the same figures, as a dict. jammer None: the
    scenario's default (chase in the jammer scenario, else none). progress=True shows the
    CLI's progress line on stderr (off by default: a library call prints nothing)."""
    args = ["--collector", _players_arg(collector), "--episodes", str(episodes), "--seed", str(seed),
            "--worlds", str(worlds), "--threads", str(threads)]
    if jammer is not None:
        args += ["--jammer", _players_arg(jammer)]
    return _run_json("eval", args + _config_args(config), progress)


def h2h(collectors, jammers, episodes=1000, seed=1, config=None, metric="score", worlds=16, threads=1,
        progress=False):
    """`uavarena h2h --json` in-process: every collector against every jammer, as a dict
    (progress as in evaluate)."""
    args = ["--collectors", _players_arg(collectors), "--jammers", _players_arg(jammers),
            "--episodes", str(episodes), "--seed", str(seed), "--metric", metric,
            "--worlds", str(worlds), "--threads", str(threads)]
    return _run_json("h2h", args + _config_args(config), progress)


def replay(collector, out, jammer=None, seed=1, episode=0, config=None, title=None):
    """`uavarena replay` in-process: writes the self-contained HTML replay page of the episode
    `eval` plays first with the same seed, players and config (`episode`: the Nth) to `out`,
    and returns its path. jammer None: the scenario's default (chase with a jammer, else none).
    Open the file in a browser; `#t=SECONDS` or `#end` after its URL opens it at that moment."""
    out = os.fspath(out)
    args = ["--collector", _players_arg(collector), "--out", out, "--seed", str(seed),
            "--episode", str(episode)]
    if jammer is not None:
        args += ["--jammer", _players_arg(jammer)]
    if title is not None:
        args += ["--title", str(title)]
    _core.run_command("replay", args + _config_args(config))
    return out


def export_weights(checkpoint, path, role="collector"):
    """Writes a D3QN checkpoint's network to `path` (.npz) for NumPy alone: one array per
    parameter (trunk0.weight [out, in], trunk0.bias, ..., value.*, advantage.*) and
    "legal_actions_offset" (-1: no flags). Q = V + A - mean(A), then illegal actions (flag
    <= 0.5 at the offset) at -1e9: docs/python.md shows the forward pass."""
    policy = load_policy(checkpoint, role=role)
    arrays = dict(policy.weights())
    offset = policy._core.legal_actions_offset
    arrays["legal_actions_offset"] = np.array(-1 if offset is None else offset, dtype=np.int64)
    path = os.fspath(path)
    partial = path + ".partial"  # renamed into place when complete: never a half-written file
    with open(partial, "wb") as f:
        np.savez(f, **arrays)
    os.replace(partial, path)
