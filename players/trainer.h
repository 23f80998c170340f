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
#include "players/lookahead_teacher.h"
#include "players/rollout.h"
#include "players/train_config.h"

namespace uavarena {

class RolloutPlanner;

struct TrainProgress {
  long long steps, total_steps, episodes;
  double steps_per_s, recent_sr, recent_dr, epsilon, eta_s, last_loss;
};

struct TrainTimes {
  double arena_s = 0, acting_s = 0, replay_s = 0, update_s = 0, eval_s = 0, checkpoint_s = 0;
  double teacher_s = 0;        // the lookahead teacher's rollouts (train.lookahead_every)
  double expert_labels_s = 0;  // the expert labelling rows as they are collected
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
  // resume state or a failed write, std::runtime_error on non-finite losses, gradients,
  // Q-values or weights: the message says so, and the last good checkpoint on disk is kept
  // (a checkpoint is only written after the weights are checked to be finite).
  void run(bool resume, const std::function<void(const TrainProgress&)>& progress);

  // Paths of policies inside `dir` are recorded relative to it in the sidecars' provenance,
  // which names `dir` as `label` (a league: "the league directory"). Call before run().
  void set_provenance_base(std::string dir, std::string label) {
    provenance_base_ = std::move(dir), provenance_base_label_ = std::move(label);
  }

  const TrainTimes& times() const { return times_; }
  // The last held-out evaluation (summary.json's final_eval; null before the first).
  const nlohmann::json& last_eval() const { return last_eval_; }
  D3QNLearner& learner() { return *learner_; }
  const ObservationLayout& layout() const { return layout_; }

 private:
  class LearnerPolicy;
  class GreedyLearner;
  struct Loop;  // the worlds, labels and clocks of one run() (trainer.cpp)
  // run()'s steps: the run directory (a new run's, or a killed one's state restored), the
  // worlds, then segments of steps, each ending in a checkpoint, then summary.json.
  void open_run(bool resume);
  void restore_loop_state(const std::string& resume_file);
  void restore_provenance();
  Loop make_loop();
  // One step of every world; false after the segment's last (or a stop request's).
  bool step(Loop& loop, long long segment_end,
            const std::function<void(const TrainProgress&)>& progress);
  void label_rows(Loop& loop);  // the teacher's labels of this step's live rows
  void label_fill_rows(Loop& loop, const float* obs,
                       const std::function<void(const float*, int, int32_t*)>& act);
  void log_finished_episodes(Loop& loop);
  void report_progress(const Loop& loop,
                       const std::function<void(const TrainProgress&)>& progress) const;
  void finish_segment(Loop& loop, long long segment_end);
  void write_summary() const;
  void checkpoint();
  [[noreturn]] void diverged(const std::string& what) const;
  void evaluate_now();
  // train.demo_policy=rollout: the planner labels `rows` (of `obs`, the learner's rows of `env`)
  // where it decides, and -1 between its decisions.
  void label_planner_rows(const VecWorld& env, const float* obs, const std::vector<int>& rows,
                          std::vector<int32_t>& labels);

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
  std::unique_ptr<GreedyLearner> greedy_learner_;  // train.lookahead_base = learner
  std::unique_ptr<LookaheadTeacher> lookahead_;    // train.lookahead_every > 0
  bool label_when_collected_ = false;              // train.expert_labels = collected
  RolloutPlanner* planner_teacher_ = nullptr;      // demonstrator_, when it is the planner
  std::vector<float> planner_obs_;
  std::vector<WorldRow> planner_rows_;
  std::vector<int32_t> planner_actions_;
  std::string teacher_name_;  // train.demo_policy as used ("auto" resolved); empty: none
  // The sidecars' "provenance" (players/provenance.h): made when the run starts; a resumed
  // run keeps the one its checkpoint recorded, so that it writes the files the uninterrupted
  // run writes.
  nlohmann::json provenance_;
  std::string provenance_base_, provenance_base_label_;
  std::mt19937_64 explore_rng_;
  long long segment_ = 0;
  // The checkpoint was written by a stop request inside segment_ (not at its end): the
  // segment goes on from there with episodes of another seed (derived from the step).
  bool stopped_mid_segment_ = false;
  long long episodes_ = 0;
  long long train_csv_lines_ = 0;
  std::string pending_train_lines_;
  TrainTimes times_;
  double previous_wall_s_ = 0;
  double last_loss_ = 0;
};

}  // namespace uavarena
