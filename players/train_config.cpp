#include "players/train_config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "core/text.h"
#include "players/policy_factory.h"
#include "players/scripted.h"

namespace uavarena {
namespace {

KeyRegistry<TrainConfig> make_train_keys() {
  KeyRegistry<TrainConfig> r;
  UAVARENA_CONFIG_KEY(r, "train.role", role, "", "collector | jammer");
  UAVARENA_CONFIG_KEY(r, "train.total_steps", total_steps, "", "learner transitions to train for");
  UAVARENA_CONFIG_KEY(r, "train.worlds", worlds, "", "worlds stepped together");
  UAVARENA_CONFIG_KEY(r, "train.threads", threads, "", "threads over worlds");
  UAVARENA_CONFIG_KEY(r, "train.checkpoint_every", checkpoint_every, "",
                      "learner steps per segment (checkpoint; episodes in flight are cut)");
  UAVARENA_CONFIG_KEY(r, "train.eval_every", eval_every, "",
                      "learner steps between evaluations (a multiple of checkpoint_every)");
  UAVARENA_CONFIG_KEY(r, "train.eval_episodes", eval_episodes, "", "episodes per evaluation");
  UAVARENA_CONFIG_KEY(
      r, "train.iot_counts", iot_counts, "",
      "device counts the worlds cycle through, e.g. 10,20,30,40 (empty: iot.count)");
  UAVARENA_CONFIG_KEY(r, "train.hidden", hidden, "", "hidden layer widths, e.g. 256,256");
  UAVARENA_CONFIG_KEY(r, "train.init", init, "",
                      "checkpoint to start from; a parent with a narrower observation layout is "
                      "mapped (new inputs start at weight 0); empty: from scratch");
  UAVARENA_CONFIG_KEY(r, "train.demo_policy", demo_policy, "",
                      "scripted policy acting during the first demo_steps: a name, or auto (greedy "
                      "for collectors, chase for jammers); empty: none");
  UAVARENA_CONFIG_KEY(r, "train.demo_steps", demo_steps, "", "learner steps of demonstrations");
  UAVARENA_CONFIG_KEY(r, "train.demo_noise", demo_noise, "",
                      "probability of a random action during demonstrations");
  UAVARENA_CONFIG_KEY(
      r, "train.expert_labels", expert_labels, "",
      "when the imitation expert labels a row: sampled (in every batch it is "
      "drawn in) or collected (once, stored with the row; same labels, fewer calls)");
  UAVARENA_CONFIG_KEY(r, "train.planner_labels", planner_labels, "",
                      "which of the rollout planner's decision steps get a label: decisions "
                      "(every one) or departures (only where it departs from its base's move)");
  UAVARENA_CONFIG_KEY(r, "train.lookahead_every", lookahead_every, "",
                      "privileged teacher: every k steps the imitation label is train.demo_policy "
                      "improved by exact rollouts with the episode's true opponent (collector, one "
                      "per world); 0: off");
  UAVARENA_CONFIG_KEY(r, "train.lookahead_base", lookahead_base, "",
                      "who flies on in the lookahead's rollouts: teacher (train.demo_policy) or "
                      "learner (the network being trained, greedy)");
  UAVARENA_CONFIG_KEY(r, "train.lookahead_fill", lookahead_fill, "",
                      "labels between the lookahead's improvement steps: none, or learner (the "
                      "learner's own greedy move, so no row is left to TD alone)");
  UAVARENA_CONFIG_KEY(r, "train.lookahead_min_gain", lookahead_min_gain, "",
                      "an improvement step keeps the base's move unless the best candidate scores "
                      "more than this above it (mission score); 0: any strict improvement");
  UAVARENA_CONFIG_KEY(r, "train.lookahead_safety_m", lookahead_safety_m, "m",
                      "a candidate must keep the collector this far from every T2 UAV over the "
                      "first 10 s of its rollout (or as far as the base's move does); 0: off");
  UAVARENA_CONFIG_KEY(r, "d3qn.learning_rate", d3qn.learning_rate, "", "Adam step size");
  UAVARENA_CONFIG_KEY(r, "d3qn.adam_epsilon", d3qn.adam_epsilon, "", "Adam epsilon");
  UAVARENA_CONFIG_KEY(r, "d3qn.gamma", d3qn.gamma, "", "discount per step");
  UAVARENA_CONFIG_KEY(r, "d3qn.batch_size", d3qn.batch_size, "", "transitions per update");
  UAVARENA_CONFIG_KEY(r, "d3qn.update_shards", d3qn.update_shards, "",
                      "shards of each batch, forward and backward in parallel over train.threads "
                      "(2 with train.threads=2 uses both cores); results depend on the shard "
                      "count, not on the thread count");
  UAVARENA_CONFIG_KEY(r, "d3qn.huber_delta", d3qn.huber_delta, "", "Huber loss delta");
  UAVARENA_CONFIG_KEY(r, "d3qn.grad_norm_clip", d3qn.grad_norm_clip, "",
                      "gradient-norm clip, <= 0 off");
  UAVARENA_CONFIG_KEY(r, "d3qn.replay_capacity", d3qn.replay_capacity, "", "replay size");
  UAVARENA_CONFIG_KEY(r, "d3qn.learning_starts", d3qn.learning_starts, "", "steps before updates");
  UAVARENA_CONFIG_KEY(r, "d3qn.train_every", d3qn.train_every, "", "learner steps per update");
  UAVARENA_CONFIG_KEY(r, "d3qn.target_update_interval", d3qn.target_update_interval, "",
                      "updates between target syncs");
  UAVARENA_CONFIG_KEY(r, "d3qn.target_tau", d3qn.target_tau, "", "1 = hard sync, (0,1) = Polyak");
  UAVARENA_CONFIG_KEY(r, "d3qn.n_step", d3qn.n_step, "", "n-step returns");
  UAVARENA_CONFIG_KEY(r, "d3qn.prioritized", d3qn.prioritized, "", "prioritised replay");
  UAVARENA_CONFIG_KEY(r, "d3qn.epsilon_start", d3qn.epsilon_start, "", "exploration at step 0");
  UAVARENA_CONFIG_KEY(r, "d3qn.epsilon_end", d3qn.epsilon_end, "", "exploration after decay");
  UAVARENA_CONFIG_KEY(r, "d3qn.epsilon_decay_fraction", d3qn.epsilon_decay_fraction, "",
                      "decay period as a fraction of train.total_steps");
  UAVARENA_CONFIG_KEY(r, "d3qn.epsilon_decay_steps", d3qn.epsilon_decay_steps, "",
                      "decay period in learner steps; > 0 overrides the fraction (so extending "
                      "a run with --resume keeps its schedule)");
  UAVARENA_CONFIG_KEY(r, "d3qn.expert_weight", d3qn.expert_weight, "",
                      "weight of the large-margin imitation loss toward train.demo_policy on "
                      "replayed states (DQfD); 0 = off");
  UAVARENA_CONFIG_KEY(r, "d3qn.expert_margin", d3qn.expert_margin, "",
                      "margin by which the expert's action must beat every other legal action");
  UAVARENA_CONFIG_KEY(r, "d3qn.expert_decay_steps", d3qn.expert_decay_steps, "",
                      "learner steps over which the imitation weight falls linearly to 0; 0 = "
                      "constant");
  UAVARENA_CONFIG_KEY(r, "d3qn.td_weight", d3qn.td_weight, "",
                      "weight of the TD loss in [0, 1]; 0 = imitation only (distillation of the "
                      "expert on the learner's own states, needs d3qn.expert_weight > 0)");
  UAVARENA_CONFIG_KEY(r, "d3qn.conservative_weight", d3qn.conservative_weight, "",
                      "weight of the conservative (CQL) term: logsumexp of Q over legal actions "
                      "minus Q of the replayed action; keeps TD from re-ranking actions the "
                      "replay never tried; 0 = off");
  return r;
}

}  // namespace

void apply_jammer_imitation_defaults(TrainConfig& c,
                                     const std::function<bool(const std::string&)>& is_set) {
  // The role's response defaults (one place for the numbers), with guard as the teacher.
  ResponseTraining r = default_response_training(Role::kJammer);
  r.steps = c.total_steps;
  const TrainConfig d = response_train_config(c, Role::kJammer, r, "guard", c.init);
  if (!is_set("train.demo_policy")) c.demo_policy = d.demo_policy;
  if (!is_set("train.demo_steps")) c.demo_steps = d.demo_steps;
  if (!is_set("train.demo_noise")) c.demo_noise = d.demo_noise;
  if (!is_set("d3qn.expert_weight")) c.d3qn.expert_weight = d.d3qn.expert_weight;
  if (!is_set("d3qn.expert_margin")) c.d3qn.expert_margin = d.d3qn.expert_margin;
  if (!is_set("d3qn.expert_decay_steps")) c.d3qn.expert_decay_steps = d.d3qn.expert_decay_steps;
}

ResponseTraining default_response_training(Role role) {
  ResponseTraining r;
  if (role == Role::kCollector) {
    r.epsilon_start = 0.1;
    r.none_share = 0.2;
    r.recipe = {{"d3qn.conservative_weight", "0.1"},
                {"d3qn.epsilon_end", "0.02"},
                {"d3qn.gamma", "0.999"},
                {"d3qn.learning_rate", "0.0001"},
                {"reward.data_on_success", "true"},
                {"reward.shaping_gamma", "0.999"}};
  } else {
    r.epsilon_start = 0.3;
    r.expert_decay = 2.0;
    r.recipe = {{"d3qn.epsilon_end", "0.02"}, {"obs.jammer_action_mask_horizon_s", "3"}};
  }
  return r;
}

const std::vector<std::string>& keys_set_per_response() {
  static const std::vector<std::string> keys = {
      "train.role",         "train.total_steps",      "train.init",         "train.demo_policy",
      "train.demo_steps",   "train.demo_noise",       "d3qn.epsilon_start", "d3qn.expert_weight",
      "d3qn.expert_margin", "d3qn.expert_decay_steps"};
  return keys;
}

std::optional<std::string> recipe_entry_error(const std::string& prefix, const std::string& key,
                                              const std::string& value) {
  const std::string name = prefix + key;
  for (const std::string& k : keys_set_per_response())
    if (k == key)
      return config_key_error(name,
                              "is set for each response by the role's own keys (steps, "
                              "epsilon_start, teacher, demo_steps, demo_noise, "
                              "expert_weight, expert_margin, expert_decay, warm_start)");
  auto starts = [&](const char* p) { return key.rfind(p, 0) == 0; };
  std::optional<std::string> err;
  if (train_keys().find(key)) {
    TrainConfig t;
    err = train_keys().set(t, key, value);
  } else if (scenario_keys().find(key) &&
             (starts("reward.") || starts("jammer_reward.") || starts("obs."))) {
    ScenarioConfig s;
    err = scenario_keys().set(s, key, value);
  } else {
    return config_key_error(name,
                            "a role's recipe holds train.*, d3qn.*, reward.*, "
                            "jammer_reward.* and obs.* keys only");
  }
  if (!err) return std::nullopt;
  const std::string own = "config key '" + key + "': ";  // the registry's prefix, renamed
  return config_key_error(name, err->rfind(own, 0) == 0 ? err->substr(own.size()) : *err);
}

void apply_recipe(const IniPairs& recipe, TrainConfig& train, ScenarioConfig& scenario) {
  for (const auto& [key, value] : recipe) {
    if (auto err = recipe_entry_error("", key, value)) throw std::invalid_argument(*err);
    std::optional<std::string> err = train_keys().find(key)
                                         ? train_keys().set(train, key, value)
                                         : scenario_keys().set(scenario, key, value);
    if (err) throw std::invalid_argument(*err);
  }
}

std::optional<std::string> validate(const ResponseTraining& r, const std::string& prefix) {
  auto bad = [&](const std::string& key, const std::string& what) {
    return config_key_error(prefix + key, what);
  };
  if (r.steps < 1) return bad("steps", "must be positive");
  if (!(r.epsilon_start >= 0 && r.epsilon_start <= 1))
    return bad("epsilon_start", "must be in [0, 1]");
  if (r.teacher.empty())
    return bad("teacher", "must be auto, none, a scripted name or a checkpoint");
  if (r.demo_steps < 0) return bad("demo_steps", "must be >= 0");
  if (!(r.demo_noise >= 0 && r.demo_noise <= 1)) return bad("demo_noise", "must be in [0, 1]");
  if (!(r.expert_weight >= 0) || !std::isfinite(r.expert_weight))
    return bad("expert_weight", "must be >= 0");
  if (!(r.expert_margin >= 0) || !std::isfinite(r.expert_margin))
    return bad("expert_margin", "must be >= 0");
  if (!(r.expert_decay >= 0 && r.expert_decay <= 1000))
    return bad("expert_decay", "must be in [0, 1000] (0: constant; above 1 it never reaches 0)");
  if (!(r.none_share >= 0 && r.none_share < 1)) return bad("none_share", "must be in [0, 1)");
  for (const auto& [key, value] : r.recipe)
    if (auto err = recipe_entry_error(prefix.substr(0, prefix.size() - 1) + ".", key, value))
      return err;
  if (r.warm_start != "parent" && r.warm_start != "scratch")
    return bad("warm_start", "must be parent or scratch");
  return std::nullopt;
}

TrainConfig response_train_config(TrainConfig t, Role role, const ResponseTraining& r,
                                  const std::string& teacher, const std::string& init) {
  t.role = role_name(role);
  t.total_steps = r.steps;
  t.init = init;
  t.d3qn.epsilon_start = r.epsilon_start;
  t.demo_policy = teacher;
  t.demo_steps = teacher.empty() ? 0 : std::min(r.demo_steps, r.steps / 4);
  t.demo_noise = r.demo_noise;
  t.d3qn.expert_weight = teacher.empty() ? 0.0 : r.expert_weight;
  t.d3qn.expert_margin = r.expert_margin;
  // At least one step, since 0 would mean "constant".
  t.d3qn.expert_decay_steps =
      r.expert_decay > 0 ? std::max<long long>(1, static_cast<long long>(r.expert_decay * r.steps))
                         : 0;
  return t;
}

std::vector<int64_t> parse_int_list(const std::string& text) {
  std::vector<int64_t> out;
  for (const std::string& item : split_list(text)) {
    char* end = nullptr;
    const long long v = std::strtoll(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') return {};
    out.push_back(v);
  }
  return out;
}

const KeyRegistry<TrainConfig>& train_keys() {
  static const KeyRegistry<TrainConfig> keys = make_train_keys();
  return keys;
}

std::optional<std::string> validate(const TrainConfig& c) {
  if (c.role != "collector" && c.role != "jammer")
    return config_key_error("train.role", "must be collector or jammer");
  if (c.total_steps < 1) return config_key_error("train.total_steps", "must be positive");
  if (c.worlds < 1 || c.worlds > 4096)
    return config_key_error("train.worlds", "must be in 1..4096");
  if (c.threads < 1 || c.threads > 256)
    return config_key_error("train.threads", "must be in 1..256");
  if (c.checkpoint_every < 1) return config_key_error("train.checkpoint_every", "must be positive");
  if (c.eval_every < c.checkpoint_every || c.eval_every % c.checkpoint_every != 0)
    return config_key_error("train.eval_every",
                            "must be a positive multiple of train.checkpoint_every");
  if (c.eval_episodes < 1) return config_key_error("train.eval_episodes", "must be positive");
  if (c.demo_steps < 0) return config_key_error("train.demo_steps", "must be >= 0");
  if (!(c.demo_noise >= 0 && c.demo_noise <= 1))
    return config_key_error("train.demo_noise", "must be in [0, 1]");
  const bool checkpoint =
      c.demo_policy.size() > 3 && c.demo_policy.compare(c.demo_policy.size() - 3, 3, ".pt") == 0;
  if (!c.demo_policy.empty() && c.demo_policy != "auto" && !is_scripted_name(c.demo_policy) &&
      c.demo_policy != "rollout" && !checkpoint)
    return config_key_error("train.demo_policy",
                            "must be auto, a scripted policy (" + scripted_names(Role::kCollector) +
                                "; " + scripted_names(Role::kJammer) +
                                "), rollout (the planner) or a checkpoint (.pt)");
  // The planner needs the worlds of the rows it labels: only labels taken at collection.
  if (c.demo_policy == "rollout" &&
      (c.expert_labels != "collected" || c.demo_steps > 0 || c.lookahead_every > 0))
    return config_key_error("train.demo_policy",
                            "rollout plans in copies of the world, so it labels the states the "
                            "learner visits when they are collected: set "
                            "train.expert_labels=collected, train.demo_steps=0 and "
                            "train.lookahead_every=0");
  if (c.d3qn.expert_weight > 0 && c.demo_policy.empty())
    return config_key_error("d3qn.expert_weight", "needs an expert: set train.demo_policy");
  if (c.lookahead_every < 0) return config_key_error("train.lookahead_every", "must be >= 0");
  if (!(c.lookahead_min_gain >= 0 && c.lookahead_min_gain <= 1))
    return config_key_error("train.lookahead_min_gain", "must be in [0, 1]");
  if (!(c.lookahead_safety_m >= 0 && c.lookahead_safety_m <= 1e4))
    return config_key_error("train.lookahead_safety_m", "must be in [0, 10000]");
  if (c.lookahead_base != "teacher" && c.lookahead_base != "learner")
    return config_key_error("train.lookahead_base", "must be teacher or learner");
  if (c.lookahead_fill != "none" && c.lookahead_fill != "learner")
    return config_key_error("train.lookahead_fill", "must be none or learner");
  if (c.expert_labels != "sampled" && c.expert_labels != "collected")
    return config_key_error("train.expert_labels", "must be sampled or collected");
  if (c.planner_labels != "decisions" && c.planner_labels != "departures")
    return config_key_error("train.planner_labels", "must be decisions or departures");
  if (c.expert_labels == "collected" && c.lookahead_every > 0)
    return config_key_error("train.expert_labels",
                            "the lookahead teacher stores its own labels (leave it at sampled)");
  if (c.lookahead_every > 0 && c.role != "collector")
    return config_key_error("train.lookahead_every",
                            "the lookahead teacher is for collectors only");
  if (c.lookahead_every > 0 && (c.demo_policy.empty() || !(c.d3qn.expert_weight > 0)))
    return config_key_error(
        "train.lookahead_every",
        "improves the imitation expert: set train.demo_policy and d3qn.expert_weight > 0");
  if (!c.iot_counts.empty()) {
    std::vector<int64_t> counts = parse_int_list(c.iot_counts);
    if (counts.empty())
      return config_key_error("train.iot_counts", "must be a comma-separated list of integers");
    for (int64_t n : counts)
      if (n < 0 || n > 100000)
        return config_key_error("train.iot_counts", "device counts must be in 0..100000");
  }
  std::vector<int64_t> hidden = parse_int_list(c.hidden);
  if (hidden.empty() && !c.hidden.empty())
    return config_key_error("train.hidden", "must be a comma-separated list of widths");
  for (int64_t h : hidden)
    if (h < 1 || h > 8192) return config_key_error("train.hidden", "widths must be in 1..8192");
  try {
    D3QNConfig d = c.d3qn;
    d.hidden_sizes = hidden;
    d.total_env_steps = c.total_steps;
    d.validate();
  } catch (const std::exception& e) {
    return std::string("d3qn config: ") + e.what();
  }
  return std::nullopt;
}

std::string run_config_ini(const ScenarioConfig& scenario, const TrainConfig& train,
                           uint64_t seed) {
  return format_ini(
      with_seed(seed, {scenario_keys().entries(scenario), train_keys().entries(train)}));
}

std::optional<std::string> resume_config_mismatch(const std::string& started,
                                                  const std::string& resumed,
                                                  const std::string& defaults) {
  // The lines that count: "section.key = value" for every key but the two that may change.
  // The seed keeps its place at the top (older files wrote it after the last
  // section, where it reads as "d3qn.seed").
  auto lines = [](const std::string& text) {
    std::vector<std::string> out;
    std::string seed = "(no seed)";
    for (const IniEntry& e : parse_ini(text, "config.ini")) {
      if (e.key == "train.total_steps" || e.key == "train.threads") continue;
      const bool is_seed =
          e.key == "seed" || (e.key.size() > 5 && e.key.substr(e.key.size() - 5) == ".seed");
      if (is_seed)
        seed = "seed = " + e.value;
      else
        out.push_back(e.key + " = " + canonical_config_value(e.value));
    }
    out.insert(out.begin(), seed);
    return out;
  };
  std::vector<std::string> a = lines(started), all_b = lines(resumed), d = lines(defaults);
  if (a[0] != all_b[0]) return "started with '" + a[0] + "', resumed with '" + all_b[0] + "'";
  // A key the started file lacks (it was added to the code later) is dropped from the
  // comparison when its resumed line is the default's: the old run behaved as the default.
  auto key_of = [](const std::string& line) { return line.substr(0, line.find(" = ")); };
  std::set<std::string> started_keys, default_lines(d.begin() + 1, d.end());
  for (const std::string& line : a) started_keys.insert(key_of(line));
  std::vector<std::string> b;
  for (const std::string& line : all_b)
    if (started_keys.count(key_of(line)) || !default_lines.count(line)) b.push_back(line);
  for (size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(nothing)", y = i < b.size() ? b[i] : "(nothing)";
    if (x != y) return "started with '" + x + "', resumed with '" + y + "'";
  }
  return std::nullopt;
}

}  // namespace uavarena
