// players/d3qn_checkpoint.cpp: checkpoints round-trip, keep their flags' offset, warm-start
// across layouts, and name the file of every failure.
#include "players/checkpoint_format.h"

#include <gtest/gtest.h>
#include "players/d3qn.h"
#include "players/policy_factory.h"

#include <torch/torch.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "tests/support/d3qn_fixtures.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_configs.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

using namespace d3qn_fixtures;
using test_support::TempDir;

// ---------------------------------------------------------------- checkpoints

TEST(D3QN, CheckpointRoundTripGivesSameQValues) {
  TempDir temp;
  const std::string& dir = temp.path;
  D3QNLearner learner(5, 4, small_config());
  fill_random(learner, 64, 11);
  for (int u = 0; u < 5; ++u) learner.update();
  nlohmann::json caller = {{"observation_layout", {{"own", 3}, {"time_left", 2}}},
                           {"action_set", "test"},
                           {"observation_spec", {{"max_uavs", 4}, {"max_devices", 10}}}};
  const std::string path = dir + "/collector.pt";
  learner.save(path, caller);
  ASSERT_TRUE(fs::exists(dir + "/collector.json"));

  std::vector<float> obs(16 * 5);
  std::mt19937_64 data(5);
  std::normal_distribution<float> normal;
  for (auto& x : obs) x = normal(data);
  std::vector<float> q_learner(16 * 4), q_policy(16 * 4), q_loaded(16 * 4);
  learner.q_values(obs.data(), 16, q_learner.data());

  D3QNPolicy policy(path, 5, 4);
  EXPECT_EQ(policy.name(), "d3qn:" + path);
  policy.q_values(obs.data(), 16, q_policy.data());
  EXPECT_EQ(q_policy, q_learner);
  std::vector<int32_t> a_policy(16), a_learner(16);
  policy.act(obs.data(), 16, 5, a_policy.data());
  learner.act_greedy(obs.data(), 16, a_learner.data());
  EXPECT_EQ(a_policy, a_learner);
  EXPECT_THROW(policy.act(obs.data(), 16, 6, a_policy.data()), std::invalid_argument);

  const nlohmann::json& sc = policy.sidecar();
  EXPECT_EQ(sc["action_set"], "test");
  EXPECT_EQ(sc["obs_dim"], 5);
  EXPECT_EQ(sc["num_actions"], 4);
  EXPECT_EQ(sc["hidden_sizes"], nlohmann::json({16, 16}));
  EXPECT_EQ(sc["updates"], 5);
  EXPECT_EQ(sc["format_version"], 1);
  EXPECT_EQ(sc["weights_fnv1a64"].get<std::string>().size(), 16u);
  ASSERT_TRUE(policy.observation_spec().has_value());
  EXPECT_EQ(policy.observation_spec()->max_uavs, 4);
  EXPECT_EQ(policy.observation_spec()->max_devices, 10);
  EXPECT_EQ(policy.observation_spec()->max_peers, ObservationSpec{}.max_peers);

  // Warm start of another learner, and the directory form of the path.
  D3QNLearner other(5, 4, [] {
    D3QNConfig c = small_config();
    c.seed = 99;
    return c;
  }());
  other.load(path);
  other.q_values(obs.data(), 16, q_loaded.data());
  EXPECT_EQ(q_loaded, q_learner);
  EXPECT_TRUE(same_parameters(other.online(), other.target()));
  learner.save(dir + "/run");
  EXPECT_TRUE(fs::exists(dir + "/run/policy.pt"));
  D3QNPolicy from_dir(dir + "/run");
  EXPECT_FALSE(from_dir.observation_spec().has_value());
  from_dir.q_values(obs.data(), 16, q_loaded.data());
  EXPECT_EQ(q_loaded, q_learner);

  // A snapshot policy is a copy: later training does not move it.
  D3QNPolicy snapshot_policy(learner.online(), "snapshot");
  learner.update();
  snapshot_policy.q_values(obs.data(), 16, q_loaded.data());
  EXPECT_EQ(q_loaded, q_learner);
}

// Expects `f` to throw FileError whose message contains each of `needles`.
template <typename F>
void expect_file_error(F f, std::vector<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no FileError thrown";
  } catch (const FileError& e) {
    for (const auto& n : needles)
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
  }
}

TEST(D3QN, LegalActionsOffsetSurvivesACheckpointAndMustMatch) {
  TempDir temp;
  const std::string path = temp.path + "/masked.pt";
  D3QNLearner learner(5, 2, small_config(), /*legal_actions_offset=*/3);
  learner.save(path);
  D3QNPolicy policy(path);
  EXPECT_EQ(policy.sidecar()["legal_actions_offset"], 3);
  std::vector<float> obs{0.3f, -1.0f, 2.0f, 0.0f, 1.0f, 0.7f, 0.1f, -0.4f, 1.0f, 0.0f};
  int32_t acted[2];
  policy.act(obs.data(), 2, 5, acted);
  EXPECT_EQ(acted[0], 1);  // flags [0, 1]
  EXPECT_EQ(acted[1], 0);  // flags [1, 0]
  D3QNPolicy copy(learner.online(), "copy");
  copy.act(obs.data(), 2, 5, acted);
  EXPECT_EQ(acted[0], 1);
  // A learner without flags refuses it as a warm start, naming the field.
  D3QNLearner plain(5, 2, small_config());
  expect_file_error([&] { plain.load(path); }, {"masked.json", "legal_actions_offset"});
  // A sidecar whose flags would not fit the input.
  std::string text = read_file(temp.path + "/masked.json");
  const std::string field = "\"legal_actions_offset\": 3";
  ASSERT_NE(text.find(field), std::string::npos);
  text.replace(text.find(field), field.size(), "\"legal_actions_offset\": 4");
  write_file_atomic(temp.path + "/masked.json", text);
  expect_file_error([&] { D3QNPolicy bad(path); }, {"masked.json", "legal_actions_offset"});
}

// A warm start across layouts: a parent without the jammer trace, mapped onto a state with it,
// computes the parent's Q-values whatever the new inputs hold; a layout it cannot be mapped
// onto is refused naming the file and the block.
TEST(D3QN, WarmStartAcrossLayoutsKeepsTheParentsQValues) {
  TempDir temp;
  const std::string path = temp.path + "/parent.pt";
  ScenarioConfig single = *scenario_preset("single");
  ScenarioConfig jam = *scenario_preset("jammer");
  jam.obs_action_mask = "none";
  const ObservationLayout parent_layout(Role::kCollector, collector_spec(single));
  const ObservationLayout child_layout(Role::kCollector, collector_spec(jam));
  ASSERT_GT(child_layout.size(), parent_layout.size());
  D3QNLearner parent(parent_layout.size(), 4, small_config());
  parent.save(path, checkpoint_sidecar(Role::kCollector, parent_layout.spec(), single));

  D3QNLearner child(child_layout.size(), 4, [] {
    D3QNConfig c = small_config();
    c.seed = 123;
    return c;
  }());
  child.load_mapped(path, child_layout);
  EXPECT_TRUE(same_parameters(child.online(), child.target()));
  std::mt19937_64 data(8);
  std::normal_distribution<float> normal;
  const int n = 8;
  std::vector<float> child_obs(n * child_layout.size()), parent_obs(n * parent_layout.size());
  for (float& x : child_obs) x = normal(data);
  for (int r = 0; r < n; ++r)
    for (const ObservationBlock& b : parent_layout.blocks()) {
      const ObservationBlock& to = child_layout.block(b.name);
      for (int k = 0; k < b.count * b.width; ++k)
        parent_obs[r * parent_layout.size() + b.offset + k] =
            child_obs[r * child_layout.size() + to.offset + k];
    }
  std::vector<float> q_parent(n * 4), q_child(n * 4);
  parent.q_values(parent_obs.data(), n, q_parent.data());
  child.q_values(child_obs.data(), n, q_child.data());
  for (int k = 0; k < n * 4; ++k) EXPECT_NEAR(q_child[k], q_parent[k], 1e-4) << k;

  // Fewer device slots than the parent had: refused.
  ScenarioConfig narrow = jam;
  narrow.obs_max_devices = 30;
  const ObservationLayout narrow_layout(Role::kCollector, collector_spec(narrow));
  D3QNLearner cramped(narrow_layout.size(), 4, small_config());
  expect_file_error([&] { cramped.load_mapped(path, narrow_layout); }, {"parent.json", "devices"});
  // Another role: refused.
  const ObservationLayout jammer_layout(Role::kJammer, jammer_spec(jam));
  D3QNLearner jammer(jammer_layout.size(), 4, small_config());
  expect_file_error([&] { jammer.load_mapped(path, jammer_layout); }, {"parent.json", "jammer"});
}

TEST(D3QN, BadCheckpointsGiveFileErrorNamingTheFile) {
  TempDir temp;
  const std::string& dir = temp.path;
  D3QNLearner learner(5, 4, small_config());
  const std::string pt = dir + "/c.pt", js = dir + "/c.json";
  learner.save(pt);
  const std::string weights = read_file(pt), sidecar = read_file(js);

  // Missing.
  expect_file_error([&] { D3QNPolicy p(dir + "/missing.pt"); }, {"missing.json"});
  // Truncated weights.
  write_file_atomic(pt, weights.substr(0, weights.size() / 2));
  expect_file_error([&] { D3QNPolicy p(pt); }, {pt, "truncated"});
  // Same size, other bytes (flipped byte): checksum.
  std::string flipped = weights;
  flipped[flipped.size() / 2] ^= 0x5a;
  write_file_atomic(pt, flipped);
  expect_file_error([&] { D3QNPolicy p(pt); }, {pt, "checksum"});
  // Foreign weights whose sidecar was made to match: the archive itself is rejected.
  std::mt19937_64 rng(1);
  std::string junk(4096, '\0');  // room for the 453 floats of the architecture
  for (auto& ch : junk) ch = static_cast<char>(rng());
  write_file_atomic(pt, junk);
  {
    nlohmann::json sc = nlohmann::json::parse(sidecar);
    sc["weights_bytes"] = junk.size();
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(junk)));
    sc["weights_fnv1a64"] = hex;
    write_file_atomic(js, sc.dump());
    expect_file_error([&] { D3QNPolicy p(pt); }, {pt, "cannot load"});
  }
  write_file_atomic(pt, weights);
  // Random bytes as sidecar; a JSON file that is not a sidecar; an unknown version.
  write_file_atomic(js, junk);
  expect_file_error([&] { D3QNPolicy p(pt); }, {js, "JSON"});
  write_file_atomic(js, "{\"hello\": 1}");
  expect_file_error([&] { D3QNPolicy p(pt); }, {js, "not a D3QN checkpoint"});
  {
    nlohmann::json sc = nlohmann::json::parse(sidecar);
    sc["format_version"] = 99;
    write_file_atomic(js, sc.dump());
    expect_file_error([&] { D3QNPolicy p(pt); }, {js, "format_version 99"});
  }
  write_file_atomic(js, sidecar);
  // Wrong dimensions.
  expect_file_error([&] { D3QNPolicy p(pt, 6, 4); }, {js, "obs_dim 5", "expected 6"});
  expect_file_error([&] { D3QNPolicy p(pt, 5, 81); }, {js, "num_actions 4"});
  {
    D3QNLearner wrong(6, 4, small_config());
    expect_file_error([&] { wrong.load(pt); }, {js, "obs_dim"});
    D3QNConfig c = small_config();
    c.hidden_sizes = {16};
    D3QNLearner narrower(5, 4, c);
    expect_file_error([&] { narrower.load(pt); }, {js, "hidden_sizes"});
  }
  // A sidecar lying about the architecture: the weights do not fit it.
  {
    nlohmann::json sc = nlohmann::json::parse(sidecar);
    sc["hidden_sizes"] = {16, 8};
    write_file_atomic(js, sc.dump());
    expect_file_error([&] { D3QNPolicy p(pt); }, {pt});
  }
  write_file_atomic(js, sidecar);
  D3QNPolicy ok(pt);  // restored files load again
  EXPECT_EQ(ok.num_actions(), 4);
}

TEST(D3QN, BadResumeFilesGiveFileErrorAndLeaveTheLearnerAlone) {
  TempDir temp;
  const std::string& dir = temp.path;
  D3QNLearner learner(5, 4, small_config());
  fill_random(learner, 40, 3);
  const std::string path = dir + "/resume.bin";
  learner.save_resume(path, {{"loop", 1}});
  const std::string bytes = read_file(path);

  D3QNLearner fresh(5, 4, small_config());
  write_file_atomic(path, bytes.substr(0, bytes.size() - 10));
  expect_file_error([&] { fresh.load_resume(path); }, {path, "truncated"});
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 1;
  write_file_atomic(path, flipped);
  expect_file_error([&] { fresh.load_resume(path); }, {path, "checksum"});
  write_file_atomic(path, "garbage that is long enough to have a header.....");
  expect_file_error([&] { fresh.load_resume(path); }, {path, "magic"});
  expect_file_error([&] { fresh.load_resume(dir + "/none.bin"); }, {"none.bin"});
  write_file_atomic(path, bytes);
  D3QNConfig c = small_config();
  c.replay_capacity = 512;
  D3QNLearner other_replay(5, 4, c);
  expect_file_error([&] { other_replay.load_resume(path); }, {path, "replay_capacity"});
  D3QNLearner other_dims(6, 4, small_config());
  expect_file_error([&] { other_dims.load_resume(path); }, {path, "obs_dim"});
  EXPECT_EQ(fresh.env_steps(), 0);
  EXPECT_EQ(fresh.replay().size(), 0);
  EXPECT_EQ(fresh.load_resume(path)["loop"], 1);
  EXPECT_EQ(fresh.env_steps(), 40);
}

// ---------------------------------------------------------------- chain MDP

}  // namespace
}  // namespace uavarena
