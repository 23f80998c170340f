// The training hyperparameters (train.* and d3qn.* keys), free of LibTorch so that configs
// and league manifests can be read and validated (and fuzzed) without it.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "arena/scenario_config.h"
#include "core/config_keys.h"
#include "players/checkpoint_format.h"

namespace uavarena {

struct TrainConfig {
  std::string role = "collector";  // collector | jammer
  long long total_steps = 200000;  // learner transitions
  int worlds = 16;
  int threads = 1;                     // threads over worlds
  long long checkpoint_every = 25000;  // learner steps per segment
  long long eval_every = 25000;        // learner steps between evaluations (multiple of the above)
  int eval_episodes = 100;
  std::string iot_counts;  // "10,20,30,40": worlds cycle through these device counts
  std::string hidden = "256,256";
  // Warm start: the weights of this checkpoint, mapped onto this run's observation layout
  // when the parent's is narrower (D3QNLearner::load_mapped). Empty: from scratch.
  std::string init;
  // Warm start from demonstrations: for the first demo_steps learner steps the behaviour
  // policy is this scripted policy (with demo_noise random actions) instead of the learner;
  // the learner learns from those transitions off-policy. Empty: no demonstrations. It is
  // also the expert of the imitation loss (d3qn.expert_weight).
  std::string demo_policy;
  long long demo_steps = 0;
  double demo_noise = 0.2;
  // When the imitation expert (demo_policy with d3qn.expert_weight > 0) labels a row:
  // "sampled" (each time the row is in a sampled batch) or "collected" (once, when the row is
  // collected; the label is stored with it). The labels are the same for an expert that reads
  // only the observation, as every scripted policy does; "collected" calls it once per
  // transition instead of batch_size times per train_every transitions (16x fewer with the
  // defaults), which matters for a slow expert: the routing greedy took 98% of an urban
  // training's time.
  std::string expert_labels = "sampled";
  // Which of the rollout planner's decision steps (train.demo_policy = rollout) get a label:
  // "decisions" (every one) or "departures" (only those where it plays another move than its
  // base's; the rest are left to TD, as the rows between decisions are).
  std::string planner_labels = "decisions";
  // A privileged teacher (players/lookahead_teacher.h): every `lookahead_every` steps the
  // imitation label is demo_policy improved by exact rollouts in the simulator, with the
  // episode's true opponent; 0 = demo_policy's own action (queried on each sampled batch).
  // Single collector only.
  int lookahead_every = 0;
  // What the lookahead improves: "teacher" (train.demo_policy flies on after each candidate
  // move) or "learner" (the network being trained flies on, greedy: one step of policy
  // iteration on the learner itself, so the labels allow for its own mistakes).
  std::string lookahead_base = "teacher";
  // Labels of the rows between improvement steps: "none" (no imitation loss there: TD alone
  // shapes them) or "learner" (the learner's own greedy move when the row was collected, so
  // every row takes the imitation loss and the policy moves only where a label improves it).
  std::string lookahead_fill = "none";
  // An improvement step keeps the base's move unless the best candidate's rollout scores more
  // than this above the base's (mission score, 0..1): near-ties are noise of the exact
  // rollouts, and labels that flip between them teach no rule. 0: any strict improvement.
  double lookahead_min_gain = 0.0;
  // A candidate must keep the collector this far from the traffic over the first 10 s of its
  // rollout (or as far as the base's move does, if that is less); 0: no such test.
  double lookahead_safety_m = 0.0;
  D3QNConfig d3qn;
};

const KeyRegistry<TrainConfig>& train_keys();

// What differs between a collector's and a jammer's training when a best response is trained
// (league/best_response.h): the budget, exploration, the teacher and its imitation, the warm
// start. Everything else comes from the [train] and [d3qn] keys.
struct ResponseTraining {
  long long steps = 200000;    // learner steps
  double epsilon_start = 0.3;  // d3qn.epsilon_start of the response
  // Demonstrations and the large-margin imitation loss toward this policy: "auto" (the
  // strongest known policy of the role against the target: the league's pool, exploit's
  // candidates), "none", or a scripted name / checkpoint.
  std::string teacher = "auto";
  long long demo_steps = 50000;  // at most a quarter of the steps
  double demo_noise = 0.1;
  double expert_weight = 1.0;  // 0: no imitation loss
  double expert_margin = 0.8;
  double expert_decay = 0.6;  // share of the steps over which the imitation weight falls to 0
  // "parent": the weights of the strongest same-role checkpoint that fits; "scratch".
  std::string warm_start = "parent";
  // Share of the training episodes without an opponent (a collector's episodes without a
  // jammer, which keep it from forgetting the plain mission); the target mixture gets the
  // rest. A jammer's is 0.
  double none_share = 0.0;
  // The role's recipe: its own values of train.*, d3qn.*, reward.*, jammer_reward.* and obs.*
  // keys, applied over the shared ones for this role's trainings only ([league.collector] and
  // [league.jammer] sections of a league config). Sorted by key.
  IniPairs recipe;
};

// The defaults of a role: the best recipe measured for it (docs/decisions.md, "The best
// recipe of each role"). A collector: the recipe of models/collector_jammer_aware.pt (gamma
// and shaping gamma 0.999, the conservative term 0.1, learning rate 1e-4, data paid on
// success, a fifth of its episodes without a jammer, exploration from 0.1). A jammer: that of
// models/jammer.pt (3 s legal-action flags, imitation decaying over twice the budget, so it
// never stops; exploration from 0.3). Both imitate their teacher.
ResponseTraining default_response_training(Role role);

// The keys a best response's training sets itself (role, budget, warm start, teacher and its
// imitation, exploration), which a recipe may not set: the ResponseTraining fields say them.
const std::vector<std::string>& keys_set_per_response();

// Why `key = value` cannot be in a role's recipe (not a train, d3qn, reward, jammer_reward or
// obs key; set per response; a bad value), naming `prefix` + key; nothing when it can.
std::optional<std::string> recipe_entry_error(const std::string& prefix, const std::string& key,
                                              const std::string& value);

// `train` and `scenario` with `recipe` applied. Throws std::invalid_argument on a bad entry.
void apply_recipe(const IniPairs& recipe, TrainConfig& train, ScenarioConfig& scenario);

// Checks the settings; `prefix` (e.g. "league.collector_") names the keys in messages.
std::optional<std::string> validate(const ResponseTraining& r, const std::string& prefix);

// `base` with the response's role, budget, exploration, teacher (empty: none) and imitation,
// and warm start (`init`: a checkpoint, empty: from scratch) applied.
TrainConfig response_train_config(TrainConfig base, Role role, const ResponseTraining& r,
                                  const std::string& teacher, const std::string& init);

// A jammer starts where the strongest scripted jammer is and RL takes it further: guard
// demonstrations and the large-margin imitation loss toward guard, decaying to 0 over the
// first 60% of the steps (docs/decisions.md, "Jammers imitate the strongest script"). Sets each of
// train.demo_policy, train.demo_steps, train.demo_noise, d3qn.expert_weight, d3qn.expert_margin and
// d3qn.expert_decay_steps for which `is_set(key)` is false.
void apply_jammer_imitation_defaults(TrainConfig& config,
                                     const std::function<bool(const std::string&)>& is_set);

// Checks the config; returns a message naming the key, or nothing.
std::optional<std::string> validate(const TrainConfig& config);

// A training run's DIR/config.ini: every scenario and training key, then the seed.
std::string run_config_ini(const ScenarioConfig& scenario, const TrainConfig& train, uint64_t seed);

// Why a run whose config.ini is `started` cannot be resumed with the config.ini text
// `resumed`: the first line that differs, or nothing. Only train.total_steps (a larger
// budget) and train.threads (the same results on any thread count) may change on resume.
// A key missing from `started` (a run begun before the key existed) is no difference when
// its line in `resumed` equals its line in `defaults` (the config.ini of default configs).
std::optional<std::string> resume_config_mismatch(const std::string& started,
                                                  const std::string& resumed,
                                                  const std::string& defaults = "");

// "16,32" or "16, 32" -> {16, 32}; empty on any malformed item.
std::vector<int64_t> parse_int_list(const std::string& text);

}  // namespace uavarena
