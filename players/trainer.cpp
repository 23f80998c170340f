#include "players/trainer.h"

#include <chrono>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "core/text.h"
#include "players/policy_factory.h"
#include "players/provenance.h"
#include "players/rollout_planner.h"
#include "players/stop_signal.h"

namespace uavarena {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kTrainCsvHeader =
    "episode,steps,return,success,dr,collision,length,epsilon,loss\n";
// The held-out evaluations, one row each; the last four columns are the 95% intervals of SR
// (Wilson) and of the score (bootstrap). Undefined values (DR, APL without a success) are empty.
constexpr const char* kEvalCsvHeader =
    "steps,wall_s,sr,dr,cr,apl,score,sr_lo,sr_hi,score_lo,score_hi\n";
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string rng_state(const std::mt19937_64& rng) {
  std::ostringstream o;
  o << rng;
  return o.str();
}

// A teacher that reads a narrower observation layout than the learner's (a pool member
// trained before the learner's state was widened): it acts on the learner's observations
// projected onto its own layout (the inputs map_layout maps it to).
class ProjectedPolicy : public Policy {
 public:
  ProjectedPolicy(std::unique_ptr<Policy> inner, std::vector<int> column)
      : inner_(std::move(inner)), column_(std::move(column)) {}
  std::string name() const override { return inner_->name(); }
  void act(const float* observations, int count, int obs_dim, int32_t* actions) override {
    const size_t width = column_.size();
    buffer_.resize(static_cast<size_t>(count) * width);  // grows once, then reused
    for (int r = 0; r < count; ++r)
      for (size_t i = 0; i < width; ++i)
        buffer_[r * width + i] = observations[static_cast<size_t>(r) * obs_dim + column_[i]];
    inner_->act(buffer_.data(), count, static_cast<int>(width), actions);
  }

 private:
  std::unique_ptr<Policy> inner_;
  std::vector<int> column_;
  std::vector<float> buffer_;
};

}  // namespace

// The learner's greedy policy, as the lookahead's base (train.lookahead_base = learner).
class Trainer::GreedyLearner : public Policy {
 public:
  explicit GreedyLearner(D3QNLearner& learner) : learner_(learner) {}
  std::string name() const override { return "learner (greedy)"; }
  void act(const float* obs, int count, int, int32_t* actions) override {
    learner_.act_greedy(obs, count, actions);
  }

 private:
  D3QNLearner& learner_;
};

// The learner as a rollout policy: epsilon-greedy while training, or a demonstrator with
// noise during the demonstration phase.
class Trainer::LearnerPolicy : public Policy {
 public:
  LearnerPolicy(D3QNLearner& learner, std::mt19937_64& rng, ObservationSpec spec)
      : learner_(learner), rng_(rng), spec_(spec) {}
  std::string name() const override { return "learner"; }
  void act(const float* obs, int count, int obs_dim, int32_t* actions) override {
    if (greedy_) {
      learner_.act_greedy(obs, count, actions);
    } else if (demonstrator_ && learner_.env_steps() < demo_steps_) {
      demonstrator_->act(obs, count, obs_dim, actions);
      // The same noise as epsilon-greedy, at the demonstration noise level.
      for (int i = 0; i < count; ++i)
        if (static_cast<double>(rng_() >> 11) * 0x1.0p-53 < demo_noise_)
          actions[i] = static_cast<int32_t>(rng_() % static_cast<uint64_t>(learner_.num_actions()));
    } else {
      learner_.act(obs, count, actions, learner_.epsilon(), rng_);
    }
  }
  std::optional<ObservationSpec> observation_spec() const override { return spec_; }
  void set_greedy(bool g) { greedy_ = g; }
  void set_demonstrator(Policy* p, long long steps, double noise) {
    demonstrator_ = p, demo_steps_ = steps, demo_noise_ = noise;
  }

 private:
  D3QNLearner& learner_;
  std::mt19937_64& rng_;
  ObservationSpec spec_;
  bool greedy_ = false;
  Policy* demonstrator_ = nullptr;
  long long demo_steps_ = 0;
  double demo_noise_ = 0;
};

Trainer::Trainer(const ScenarioConfig& scenario, const TrainConfig& config, Side opponents,
                 std::string out_dir, uint64_t seed, TrainEvaluator evaluator)
    : scenario_(scenario),
      config_(config),
      opponents_(std::move(opponents)),
      out_dir_(std::move(out_dir)),
      seed_(seed),
      evaluator_(std::move(evaluator)),
      role_(config.role == "jammer" ? Role::kJammer : Role::kCollector),
      layout_(role_, role_ == Role::kJammer ? jammer_spec(scenario) : collector_spec(scenario)),
      explore_rng_(derive_seed(seed, seed_stream::kExploration)) {
  D3QNConfig d = config_.d3qn;
  d.hidden_sizes = parse_int_list(config_.hidden);
  d.total_env_steps = config_.total_steps;
  d.seed = derive_seed(seed, seed_stream::kLearnerInit);
  const KinematicsConfig& k = role_ == Role::kCollector ? scenario.collector : scenario.jammer;
  learner_ = std::make_unique<D3QNLearner>(layout_.size(), VelocitySet(k, scenario.step_s).size(),
                                           d, layout_.legal_actions_offset());
  policy_ = std::make_unique<LearnerPolicy>(*learner_, explore_rng_, layout_.spec());
  const bool imitate = config_.d3qn.expert_weight > 0;
  if (!config_.demo_policy.empty() && (config_.demo_steps > 0 || imitate)) {
    std::string name = config_.demo_policy;
    if (name == "auto") name = role_ == Role::kCollector ? "greedy" : "chase";
    teacher_name_ = name;
    demonstrator_ = load_policy(name, role_, scenario_, derive_seed(seed, seed_stream::kTeacher));
    if (std::optional<ObservationSpec> own = demonstrator_->observation_spec();
        own && !(*own == layout_.spec())) {
      const ObservationLayout teacher(role_, *own);
      std::vector<int> column;
      if (auto why = map_layout(teacher, layout_, &column))
        throw FileError(name + ": the teacher's observation layout cannot be read from the " +
                        "learner's (train.demo_policy): " + *why);
      demonstrator_ = std::make_unique<ProjectedPolicy>(std::move(demonstrator_), column);
    }
    if (demonstrator_->plans_in_worlds() &&
        (config_.demo_steps > 0 || config_.lookahead_every > 0 ||
         config_.expert_labels != "collected"))
      throw std::invalid_argument(
          "config key 'train.demo_policy': " + name +
          " plans in copies of the world, so it "
          "labels the states the learner visits when they are collected: set "
          "train.expert_labels=collected, train.demo_steps=0 and train.lookahead_every=0");
    if (config_.demo_steps > 0)
      policy_->set_demonstrator(demonstrator_.get(), config_.demo_steps, config_.demo_noise);
    if (config_.lookahead_every > 0) {
      if (scenario_.collector_count != 1)
        throw std::invalid_argument(
            "config key 'train.lookahead_every': the lookahead teacher needs one collector per "
            "world (collector.count = " +
            std::to_string(scenario_.collector_count) + ")");
      if (config_.lookahead_base == "learner")
        greedy_learner_ = std::make_unique<GreedyLearner>(*learner_);
      Policy& base = greedy_learner_ ? static_cast<Policy&>(*greedy_learner_) : *demonstrator_;
      lookahead_ = std::make_unique<LookaheadTeacher>(base, layout_, config_.lookahead_every,
                                                      config_.lookahead_min_gain,
                                                      config_.lookahead_safety_m);
      learner_->use_stored_labels();
    } else if (imitate && config_.expert_labels == "collected") {
      learner_->use_stored_labels();
      label_when_collected_ = true;
      planner_teacher_ = dynamic_cast<RolloutPlanner*>(demonstrator_.get());
    } else if (imitate) {
      const int dim = layout_.size();
      learner_->set_expert(
          [expert = demonstrator_.get(), dim](const float* obs, int count, int32_t* actions) {
            expert->act(obs, count, dim, actions);
          });
    }
  }
}

Trainer::~Trainer() = default;

void Trainer::label_planner_rows(const VecWorld& env, const float* obs,
                                 const std::vector<int>& rows, std::vector<int32_t>& labels) {
  // The planner labels its decision steps only (the rows between them would teach its base).
  const int D = layout_.size();
  planner_obs_.resize(rows.size() * static_cast<size_t>(D));
  planner_rows_.resize(rows.size());
  planner_actions_.resize(rows.size());
  const int K = env.collectors_per_world();
  for (size_t i = 0; i < rows.size(); ++i) {
    std::copy_n(obs + static_cast<size_t>(rows[i]) * D, D, planner_obs_.data() + i * D);
    const int w = role_ == Role::kCollector ? rows[i] / K : rows[i];
    planner_rows_[i] = {&env.world(w), role_ == Role::kCollector ? rows[i] % K : -1,
                        env.seed_of(w)};
  }
  if (rows.empty()) return;
  planner_teacher_->act_in_worlds(planner_obs_.data(), static_cast<int>(rows.size()), D,
                                  planner_rows_.data(), planner_actions_.data());
  const std::vector<PlannerDecision>& decided = planner_teacher_->last_decisions();
  const bool departures_only = config_.planner_labels == "departures";
  for (size_t i = 0; i < rows.size(); ++i) {
    const bool labelled = departures_only ? decided[i].departs() : !decided[i].candidates.empty();
    labels[rows[i]] = labelled ? planner_actions_[i] : -1;
  }
}

void Trainer::diverged(const std::string& what) const {
  throw std::runtime_error(
      what + "; training stopped at learner step " + std::to_string(learner_->env_steps()) +
      (std::filesystem::exists(out_dir_ + "/resume.bin")
           ? ", the last good checkpoint (" + out_dir_ + "/policy.pt, resume.bin) is kept"
           : ", before its first checkpoint"));
}

void Trainer::checkpoint() {
  auto t = Clock::now();
  if (!learner_->weights_finite())
    diverged("non-finite network weights after " + std::to_string(learner_->updates()) +
             " updates");
  const std::string train_csv = out_dir_ + "/train.csv";
  if (!pending_train_lines_.empty()) {
    pending_train_lines_.pop_back();  // append_line_durable adds the final newline
    append_line_durable(train_csv, pending_train_lines_);
    pending_train_lines_.clear();
  }
  nlohmann::json sidecar = checkpoint_sidecar(role_, layout_.spec(), scenario_);
  sidecar["provenance"] = provenance_;
  learner_->save(out_dir_ + "/policy.pt", sidecar);
  nlohmann::json state = {{"segment", segment_},
                          {"stopped_mid_segment", stopped_mid_segment_},
                          {"episodes", episodes_},
                          {"train_csv_lines", train_csv_lines_},
                          {"eval_csv_lines", eval_csv_lines_},
                          {"wall_s", previous_wall_s_ + times_.total_s},
                          {"explore_rng", rng_state(explore_rng_)},
                          {"last_loss", last_loss_},
                          {"last_eval", last_eval_}};
  learner_->save_resume(out_dir_ + "/resume.bin", state);
  times_.checkpoint_s += since(t);
}

void Trainer::evaluate_now() {
  if (!evaluator_) return;
  auto t = Clock::now();
  policy_->set_greedy(true);
  last_eval_ = evaluator_(*policy_);
  policy_->set_greedy(false);
  times_.eval_s += since(t);
  std::ostringstream line;
  line.precision(6);
  // An undefined metric (null in JSON, n/a in text: DR and APL without a successful mission) is
  // an empty field, CSV's missing value.
  auto number = [&](const char* key) {
    const auto it = last_eval_.find(key);
    std::ostringstream field;
    field.precision(6);
    if (it != last_eval_.end() && it->is_number()) field << it->get<double>();
    return field.str();
  };
  auto bound = [&](const char* key, int side) {
    const auto it = last_eval_.find(key);
    std::ostringstream field;
    field.precision(6);
    if (it != last_eval_.end() && it->is_array() && it->size() == 2 && (*it)[side].is_number())
      field << (*it)[side].get<double>();
    return field.str();
  };
  line << learner_->env_steps() << "," << previous_wall_s_ + times_.total_s << "," << number("sr")
       << "," << number("dr") << "," << number("cr") << "," << number("apl") << ","
       << number("score") << "," << bound("sr_ci", 0) << "," << bound("sr_ci", 1) << ","
       << bound("score_ci", 0) << "," << bound("score_ci", 1);
  append_line_durable(out_dir_ + "/eval.csv", line.str());
  ++eval_csv_lines_;
}

namespace {

// A run started before eval.csv had its interval columns: its rows get them empty (unknown), so
// that it resumes and reads as a newer one.
void upgrade_eval_csv(const std::string& path) {
  constexpr const char* kOldHeader = "steps,wall_s,sr,dr,cr,apl,score\n";
  if (!std::filesystem::exists(path)) return;
  const std::string text = read_file(path);
  if (text.compare(0, std::strlen(kOldHeader), kOldHeader) != 0) return;
  std::string upgraded = kEvalCsvHeader;
  for (const std::string& row : split_lines(text.substr(std::strlen(kOldHeader))))
    upgraded += row + ",,,,\n";
  write_file_atomic(path, upgraded);
}

// Drops the log records written after the checkpoint (a kill between the two writes): `path`
// keeps its header and its first `records` records.
void keep_log_records(const std::string& path, long long records, const char* header) {
  std::string text = std::filesystem::exists(path) ? read_file(path) : "";
  if (text.compare(0, std::string(header).size(), header) != 0)
    throw FileError(path + ": does not start with the header '" +
                    std::string(header, std::string(header).size() - 1) +
                    "' (not this run's log, or edited)");
  size_t end = 0;
  for (long long line = 0; line <= records; ++line) {  // the header, then the records
    size_t nl = text.find('\n', end);
    if (nl == std::string::npos) throw FileError(path + ": has fewer records than resume.bin says");
    end = nl + 1;
  }
  if (end != text.size()) write_file_atomic(path, text.substr(0, end));
}

}  // namespace

// What one run() keeps between its steps: the worlds and their rollout, the teacher's labels
// and their buffers, the recent episodes behind the progress line, and the clocks.
struct Trainer::Loop {
  std::unique_ptr<VecWorld> env;
  std::unique_ptr<Rollout> rollout;
  bool collector = true;
  int rows = 0;  // the learner's rows: every collector of every world, or every jammer
  const AgentRows* learner_rows = nullptr;
  int D = 0;  // the learner's observation width
  // The teacher's label of each row for this step (-1: none), and the rows a batch labels.
  std::vector<int32_t> labels;
  std::vector<int> fill_rows;
  std::vector<float> fill_obs;
  std::vector<int32_t> fill_actions;
  std::vector<ObservationLayout> opponent_layouts;  // the lookahead teacher's opponent models
  std::deque<std::pair<bool, double>> recent;       // (success, DR) of the last 100 episodes
  Clock::time_point start = Clock::now();
  long long start_steps = 0;
  double updates_s = 0, replay_s = 0;
};

void Trainer::run(bool resume, const std::function<void(const TrainProgress&)>& progress) {
  open_run(resume);
  Loop loop = make_loop();
  // The update's batch shards run on the worlds' threads (they never run at the same time).
  learner_->set_thread_pool(&loop.env->pool());
  struct Unset {
    D3QNLearner& learner;
    ~Unset() { learner.set_thread_pool(nullptr); }
  } unset_pool{*learner_};
  const StopSignalScope stop_on_signal;
  while (learner_->env_steps() < config_.total_steps) {
    const long long segment_end =
        std::min<long long>((segment_ + 1) * config_.checkpoint_every, config_.total_steps);
    const uint64_t segment_seed = derive_seed(seed_, static_cast<uint64_t>(segment_));
    loop.rollout->reset(stopped_mid_segment_ ? derive_seed(segment_seed, static_cast<uint64_t>(
                                                                             learner_->env_steps()))
                                             : segment_seed);
    stopped_mid_segment_ = false;
    while (step(loop, segment_end, progress)) {
    }
    finish_segment(loop, segment_end);
  }
  times_.total_s = since(loop.start);
  write_summary();
}

void Trainer::open_run(bool resume) {
  // The warm start comes before anything is written, so a bad parent leaves nothing behind.
  if (!resume && !config_.init.empty()) learner_->load_mapped(config_.init, layout_);
  ensure_writable_dir(out_dir_);
  const std::string train_csv = out_dir_ + "/train.csv", eval_csv = out_dir_ + "/eval.csv";
  const std::string resume_file = out_dir_ + "/resume.bin";
  const std::string config_ini = out_dir_ + "/config.ini";
  const std::string run_config_text = run_config_ini(scenario_, config_, seed_);
  if (resume) {
    // A resumed run must be the run that was started: same seed, scenario and training keys.
    if (!std::filesystem::exists(config_ini))
      throw FileError(config_ini + ": missing; cannot tell which run this directory holds");
    // A key added since the run started behaved as its preset's value.
    const std::optional<ScenarioConfig> preset = scenario_preset(scenario_.name);
    const std::string defaults =
        run_config_ini(preset ? *preset : ScenarioConfig(), TrainConfig(), seed_);
    if (auto why = resume_config_mismatch(read_file(config_ini), run_config_text, defaults))
      throw FileError(config_ini +
                      ": --resume with other settings than the run was started with (" + *why +
                      "); only train.total_steps and train.threads may change");
    restore_loop_state(resume_file);
    keep_log_records(train_csv, train_csv_lines_, kTrainCsvHeader);
    upgrade_eval_csv(eval_csv);
    keep_log_records(eval_csv, eval_csv_lines_, kEvalCsvHeader);
    restore_provenance();
  } else {
    provenance_ = training_provenance(config_, seed_, opponents_, teacher_name_, provenance_base_,
                                      provenance_base_label_);
    if (std::filesystem::exists(resume_file))
      throw FileError(out_dir_ +
                      ": already holds a training run (resume.bin); use --resume or another --out");
    // A run killed before its first checkpoint leaves logs but nothing to resume from; do not
    // overwrite them silently either.
    if (std::filesystem::exists(train_csv))
      throw FileError(out_dir_ +
                      ": holds train.csv of a run that never reached a checkpoint; --resume "
                      "starts it again, or use another --out");
    write_file_atomic(train_csv, kTrainCsvHeader);
    write_file_atomic(eval_csv, kEvalCsvHeader);
  }
  write_file_atomic(config_ini, run_config_text);
}

void Trainer::restore_loop_state(const std::string& resume_file) {
  nlohmann::json state = learner_->load_resume(resume_file);
  try {
    segment_ = state.at("segment").get<long long>();
    stopped_mid_segment_ = state.value("stopped_mid_segment", false);
    episodes_ = state.at("episodes").get<long long>();
    train_csv_lines_ = state.at("train_csv_lines").get<long long>();
    eval_csv_lines_ = state.at("eval_csv_lines").get<long long>();
    previous_wall_s_ = state.at("wall_s").get<double>();
    last_loss_ = state.at("last_loss").get<double>();
    last_eval_ = state.at("last_eval");
    std::istringstream in(state.at("explore_rng").get<std::string>());
    in >> explore_rng_;
  } catch (const std::exception& e) {
    throw FileError(resume_file + ": loop state is incomplete (" + e.what() + ")");
  }
}

void Trainer::restore_provenance() {
  // The provenance of the run's start; a checkpoint written before sidecars had one gets this
  // process's, marked so.
  const std::string sidecar = checkpoint_files(out_dir_ + "/policy.pt").sidecar;
  try {
    const nlohmann::json saved = nlohmann::json::parse(read_file(sidecar));
    if (saved.is_object() && saved.contains("provenance") && saved["provenance"].is_object())
      provenance_ = saved["provenance"];
  } catch (const std::exception&) {
    // An unreadable sidecar is refused where the weights are loaded; here it has none.
  }
  if (provenance_.is_null()) {
    provenance_ = training_provenance(config_, seed_, opponents_, teacher_name_, provenance_base_,
                                      provenance_base_label_);
    provenance_["recorded_on_resume"] = true;
  }
}

Trainer::Loop Trainer::make_loop() {
  Loop loop;
  // Worlds cycle through the device counts asked for; one compiled scenario per count.
  const std::vector<int64_t> counts = parse_int_list(config_.iot_counts);
  std::vector<std::shared_ptr<const Scenario>> per_count;
  for (int64_t count : counts) {
    ScenarioConfig c = scenario_;
    c.iot_count = static_cast<int>(count);
    per_count.push_back(compile_scenario(c));
  }
  if (per_count.empty()) per_count.push_back(compile_scenario(scenario_));
  std::vector<std::shared_ptr<const Scenario>> scenarios;
  for (int w = 0; w < config_.worlds; ++w) scenarios.push_back(per_count[w % per_count.size()]);
  loop.env = std::make_unique<VecWorld>(scenarios, config_.threads, collector_spec(scenario_),
                                        jammer_spec(scenario_));
  const VecWorld& env = *loop.env;
  Side mine = Side::single(policy_.get());
  loop.rollout = std::make_unique<Rollout>(*loop.env, role_ == Role::kCollector ? mine : opponents_,
                                           role_ == Role::kJammer ? mine : opponents_);
  loop.rollout->keep_transitions(true);
  loop.collector = role_ == Role::kCollector;
  loop.rows = loop.collector ? env.num_worlds() * env.collectors_per_world() : env.num_worlds();
  loop.learner_rows = loop.collector ? &env.collector_rows() : &env.jammer_rows();
  loop.D = layout_.size();
  loop.labels.assign(loop.rows, -1);
  for (Policy* p : opponents_.members)  // null: "none", an episode without a jammer
    loop.opponent_layouts.emplace_back(
        Role::kJammer, p ? p->observation_spec().value_or(env.jammer_layout().spec())
                         : env.jammer_layout().spec());
  loop.start_steps = learner_->env_steps();
  loop.start = Clock::now();
  return loop;
}

void Trainer::label_fill_rows(Loop& loop, const float* obs,
                              const std::function<void(const float*, int, int32_t*)>& act) {
  const int D = loop.D;
  loop.fill_obs.resize(loop.fill_rows.size() * static_cast<size_t>(D));
  for (size_t i = 0; i < loop.fill_rows.size(); ++i)
    std::copy_n(obs + static_cast<size_t>(loop.fill_rows[i]) * D, D, loop.fill_obs.data() + i * D);
  loop.fill_actions.resize(loop.fill_rows.size());
  if (!loop.fill_rows.empty())
    act(loop.fill_obs.data(), static_cast<int>(loop.fill_rows.size()), loop.fill_actions.data());
  for (size_t i = 0; i < loop.fill_rows.size(); ++i)
    loop.labels[loop.fill_rows[i]] = loop.fill_actions[i];
}

void Trainer::label_rows(Loop& loop) {
  const VecWorld& env = *loop.env;
  const std::vector<uint8_t>& live = loop.learner_rows->live;
  if (lookahead_) {
    // The lookahead teacher labels each live row before the step (it plays from the state the
    // row's observation shows), with the opponent the world drew for this episode.
    auto t = Clock::now();
    for (int w = 0; w < loop.rows; ++w) {
      if (!live[w]) continue;
      const World& world = env.world(w);
      const bool jammer = world.has_jammer() && !opponents_.members.empty();
      const int m = jammer ? loop.rollout->jammer_member(w) : 0;
      loop.labels[w] = lookahead_->label(world, jammer ? opponents_.members[m] : nullptr,
                                         jammer ? loop.opponent_layouts[m] : env.jammer_layout());
    }
    if (config_.lookahead_fill == "learner") {
      // The rows without an improvement take the learner's own greedy move.
      loop.fill_rows.clear();
      for (int w = 0; w < loop.rows; ++w)
        if (live[w] && loop.labels[w] < 0) loop.fill_rows.push_back(w);
      label_fill_rows(
          loop, env.collector_rows().obs.data(),
          [&](const float* obs, int n, int32_t* out) { learner_->act_greedy(obs, n, out); });
    }
    times_.teacher_s += since(t);
  } else if (label_when_collected_) {
    // The expert labels the live rows from the observations they act on now.
    auto t = Clock::now();
    loop.fill_rows.clear();
    for (int w = 0; w < loop.rows; ++w) {
      loop.labels[w] = -1;
      if (live[w]) loop.fill_rows.push_back(w);
    }
    if (planner_teacher_) {
      label_planner_rows(env, loop.learner_rows->obs.data(), loop.fill_rows, loop.labels);
    } else {
      label_fill_rows(
          loop, loop.learner_rows->obs.data(),
          [&](const float* obs, int n, int32_t* out) { demonstrator_->act(obs, n, loop.D, out); });
    }
    times_.expert_labels_s += since(t);
  }
}

bool Trainer::step(Loop& loop, long long segment_end,
                   const std::function<void(const TrainProgress&)>& progress) {
  const AgentRows& rows = *loop.learner_rows;
  long long live_rows = 0;
  for (uint8_t l : rows.live) live_rows += l;
  test_signal_point(learner_->env_steps());
  // A stop request (SIGTERM, SIGINT) ends the segment here, as its last step would.
  const bool cut = learner_->env_steps() + live_rows >= segment_end || stop_signal() != 0;
  label_rows(loop);
  try {
    loop.rollout->step();
  } catch (const FileError&) {
    throw;
  } catch (const std::runtime_error& e) {
    diverged(e.what());  // a non-finite Q-value while acting
  }
  auto t = Clock::now();
  const float* obs = loop.collector ? loop.rollout->last_collector_obs().data()
                                    : loop.rollout->last_jammer_obs().data();
  const std::vector<int32_t>& actions =
      loop.collector ? loop.rollout->collector_actions() : loop.rollout->jammer_actions();
  const size_t D = static_cast<size_t>(loop.D);
  for (int r = 0; r < loop.rows; ++r) {
    if (!rows.acted[r]) continue;
    const bool episode_ended = rows.terminated[r] || rows.truncated[r] || cut;
    learner_->add(r, obs + r * D, actions[r], rows.rewards[r], rows.next_obs.data() + r * D,
                  rows.terminated[r], episode_ended, loop.labels[r]);
  }
  loop.replay_s += since(t);
  t = Clock::now();
  try {
    while (learner_->updates_due() > 0) last_loss_ = learner_->update();
  } catch (const std::runtime_error& e) {
    diverged(e.what());  // a non-finite loss or gradient
  }
  loop.updates_s += since(t);
  log_finished_episodes(loop);
  times_.total_s = since(loop.start);
  if (progress) report_progress(loop, progress);
  return !cut;
}

void Trainer::log_finished_episodes(Loop& loop) {
  for (const FinishedEpisode& f : loop.env->finished()) {
    const EpisodeMetrics& m = f.metrics;
    double dr = m.data_rate();
    loop.recent.emplace_back(m.success, dr);
    if (loop.recent.size() > 100) loop.recent.pop_front();
    std::ostringstream line;
    line.precision(6);
    line << episodes_++ << "," << learner_->env_steps() << ","
         << (loop.collector ? m.return_collector : m.return_jammer) << "," << m.success << "," << dr
         << "," << m.collision << "," << m.steps << "," << learner_->epsilon() << "," << last_loss_
         << "\n";
    pending_train_lines_ += line.str();
    ++train_csv_lines_;
  }
}

void Trainer::report_progress(const Loop& loop,
                              const std::function<void(const TrainProgress&)>& progress) const {
  double sr = 0, drs = 0;
  int succ = 0;
  for (auto& [s, d] : loop.recent) {
    sr += s;
    if (s) drs += d, ++succ;
  }
  long long done = learner_->env_steps() - loop.start_steps;
  double rate = done / std::max(1e-9, times_.total_s);
  progress({learner_->env_steps(), config_.total_steps, episodes_, rate,
            loop.recent.empty() ? 0 : sr / loop.recent.size(), succ ? drs / succ : 0,
            learner_->epsilon(),
            (config_.total_steps - learner_->env_steps()) / std::max(rate, 1e-9), last_loss_});
}

void Trainer::finish_segment(Loop& loop, long long segment_end) {
  stopped_mid_segment_ = learner_->env_steps() < segment_end;  // only a stop request does that
  if (!stopped_mid_segment_) ++segment_;
  times_.arena_s = loop.rollout->times().arena_s;
  times_.acting_s = loop.rollout->times().acting_s;
  times_.replay_s = loop.replay_s;
  times_.update_s = loop.updates_s;
  if (!stopped_mid_segment_ && (segment_ % (config_.eval_every / config_.checkpoint_every) == 0 ||
                                learner_->env_steps() >= config_.total_steps))
    evaluate_now();
  times_.total_s = since(loop.start);
  checkpoint();
  if (stop_signal() != 0 && learner_->env_steps() < config_.total_steps)
    throw Interrupted(stop_signal(), "stopped by " + signal_name(stop_signal()) +
                                         " at learner step " +
                                         std::to_string(learner_->env_steps()) + "; " + out_dir_ +
                                         " holds its checkpoint: continue with --resume");
}

void Trainer::write_summary() const {
  nlohmann::json summary = {{"role", config_.role},
                            {"steps", learner_->env_steps()},
                            {"updates", learner_->updates()},
                            {"episodes", episodes_},
                            {"wall_s", previous_wall_s_ + times_.total_s},
                            {"final_eval", last_eval_},
                            {"time_breakdown_s",
                             {{"arena", times_.arena_s},
                              {"acting", times_.acting_s},
                              {"replay", times_.replay_s},
                              {"gradient_updates", times_.update_s},
                              {"evaluation", times_.eval_s},
                              {"checkpoints", times_.checkpoint_s},
                              {"lookahead_teacher", times_.teacher_s},
                              {"expert_labels", times_.expert_labels_s},
                              {"this_session_total", times_.total_s}}}};
  if (lookahead_)  // how often the teacher's label differs from its base's move
    summary["lookahead_this_session"] = {{"improvement_steps", lookahead_->improvement_steps()},
                                         {"improved_labels", lookahead_->improved_labels()}};
  write_file_atomic(out_dir_ + "/summary.json", summary.dump(2) + "\n");
}

}  // namespace uavarena
