// Training one D3QN policy for a role (collector or jammer) against a fixed opponent side
// (a policy or mixture), through the rollouts. Writes into an output directory:
//   train.csv    one line per finished episode (return, success, DR, collision, ...)
//   eval.csv     one line per periodic evaluation on held-out seeds
//   policy.pt / policy.json   the latest weights and sidecar (observation layout, ...)
//   resume.bin   learner, replay and loop state for --resume
//   summary.json final evaluation, wall time and its breakdown
//
// Checkpoints fall on segment boundaries: every `checkpoint_every` learner steps the
// episodes in flight are cut (stored as truncated transitions, which bootstrap) and the
// worlds restart with the next segment's seeds. A checkpoint thus holds no world state,
// and a run resumed from one continues exactly as the uninterrupted run does.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "arena/scenario_config.h"
#include "players/d3qn.h"
#include "players/rollout.h"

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
  // Warm start from demonstrations: for the first demo_steps learner steps the behaviour
  // policy is this scripted policy (with demo_noise random actions) instead of the learner;
  // the learner learns from those transitions off-policy. Empty: no demonstrations.
  std::string demo_policy;
  long long demo_steps = 0;
  double demo_noise = 0.2;
  D3QNConfig d3qn;
};

const KeyRegistry<TrainConfig>& train_keys();

// Checks the config; returns a message naming the key, or nothing.
std::optional<std::string> validate(const TrainConfig& config);

struct TrainProgress {
  long long steps, total_steps, episodes;
  double steps_per_s, recent_sr, recent_dr, epsilon, eta_s, last_loss;
};

struct TrainTimes {
  double arena_s = 0, acting_s = 0, replay_s = 0, update_s = 0, eval_s = 0, checkpoint_s = 0;
  double total_s = 0;
};

// Evaluates a greedy policy of the learner's role on held-out episodes and returns at least
// {"sr", "dr", "cr", "apl", "score"} (the analysis layer provides it, with intervals).
using TrainEvaluator = std::function<nlohmann::json(Policy& greedy)>;

class Trainer {
 public:
  // `opponents` plays the other role (may be empty: no jammer, or hover). Not owned.
  Trainer(const ScenarioConfig& scenario, const TrainConfig& config, Side opponents,
          std::string out_dir, uint64_t seed, TrainEvaluator evaluator);
  ~Trainer();

  // Trains to total_steps (from the resume file when `resume`). Throws FileError on bad
  // resume state, std::runtime_error on non-finite losses (the last checkpoint is kept).
  void run(bool resume, const std::function<void(const TrainProgress&)>& progress);

  const TrainTimes& times() const { return times_; }
  D3QNLearner& learner() { return *learner_; }
  const ObservationLayout& layout() const { return layout_; }

 private:
  class LearnerPolicy;
  void checkpoint();
  void evaluate_now();
  void start_segment();

  ScenarioConfig scenario_;
  TrainConfig config_;
  Side opponents_;
  std::string out_dir_;
  uint64_t seed_;
  TrainEvaluator evaluator_;
  nlohmann::json last_eval_;
  long long eval_csv_lines_ = 0;
  Role role_;
  ObservationLayout layout_;
  std::unique_ptr<D3QNLearner> learner_;
  std::unique_ptr<LearnerPolicy> policy_;
  std::unique_ptr<Policy> demonstrator_;
  std::mt19937_64 explore_rng_;
  long long segment_ = 0;
  long long episodes_ = 0;
  long long train_csv_lines_ = 0;
  std::string pending_train_lines_;
  TrainTimes times_;
  double previous_wall_s_ = 0;
  double last_loss_ = 0;
};

}  // namespace uavarena
