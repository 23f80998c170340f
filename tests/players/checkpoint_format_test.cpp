// players/checkpoint_format.h, directly: file names, the checksum, and the sidecar reader on
// the committed models' sidecars and on edits of them.
#include "players/checkpoint_format.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "core/atomic_file.h"

namespace uavarena {
namespace {

std::string model(const std::string& name) {
  return std::string(UAVARENA_TEST_DATA) + "/../../models/" + name;
}

TEST(CheckpointFormat, FilesOfAPathOrADirectory) {
  EXPECT_EQ(checkpoint_files("models/a.pt").weights, "models/a.pt");
  EXPECT_EQ(checkpoint_files("models/a.pt").sidecar, "models/a.json");
  EXPECT_EQ(checkpoint_files("models/a.json").weights, "models/a.pt");
  EXPECT_EQ(checkpoint_files("runs/r").weights, "runs/r/policy.pt");
  EXPECT_EQ(checkpoint_files("runs/r").sidecar, "runs/r/policy.json");
}

TEST(CheckpointFormat, ChecksumIsFnv1a64) {
  // The published FNV-1a 64-bit values of "" and "a".
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(hex64(0xaf63dc4c8601ec8cULL), "af63dc4c8601ec8c");
  EXPECT_EQ(hex64(1), "0000000000000001");
}

TEST(CheckpointFormat, TheCommittedSidecarsDescribeTheirWeights) {
  for (const char* name :
       {"collector_single", "collector_jammer_aware", "jammer", "collector_urban"}) {
    const CheckpointFiles files = checkpoint_files(model(std::string(name) + ".pt"));
    const SidecarInfo info = parse_checkpoint_sidecar(read_file(files.sidecar), files.sidecar);
    const std::string weights = read_file(files.weights);
    EXPECT_EQ(info.weights_bytes, static_cast<int64_t>(weights.size())) << name;
    EXPECT_EQ(info.weights_fnv1a64, hex64(fnv1a64(weights))) << name;
    EXPECT_GE(info.weights_bytes, 4 * info.parameter_count) << name;
    EXPECT_EQ(info.hidden_sizes, (std::vector<int64_t>{256, 256})) << name;
    const ObservationSpec spec = spec_from_sidecar(info.json, files.sidecar);
    EXPECT_EQ(
        ObservationLayout(info.json["role"] == "jammer" ? Role::kJammer : Role::kCollector, spec)
            .size(),
        static_cast<size_t>(info.obs_dim))
        << name;
  }
}

// Each edit of a valid sidecar gives a FileError naming the file and containing `expect`.
TEST(CheckpointFormat, EditedSidecarsAreRefusedByName) {
  const std::string path = checkpoint_files(model("collector_single.pt")).sidecar;
  const nlohmann::json good = nlohmann::json::parse(read_file(path));
  auto refused = [&](const std::function<void(nlohmann::json&)>& edit, const std::string& expect,
                     int64_t obs_dim = -1, int64_t actions = -1) {
    nlohmann::json j = good;
    edit(j);
    try {
      parse_checkpoint_sidecar(j.dump(), "edited.json", obs_dim, actions);
      ADD_FAILURE() << "accepted a sidecar that should fail with '" << expect << "'";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("edited.json"), std::string::npos) << what;
      EXPECT_NE(what.find(expect), std::string::npos) << what;
    }
  };
  refused([](nlohmann::json& j) { j["format"] = "other"; }, "format");
  refused([](nlohmann::json& j) { j["format_version"] = 99; }, "format_version");
  refused([](nlohmann::json& j) { j["obs_dim"] = -1; }, "obs_dim");
  refused([](nlohmann::json& j) { j["num_actions"] = kMaxActions + 1; }, "num_actions");
  refused([](nlohmann::json& j) { j["hidden_sizes"] = {256, 0}; }, "hidden_sizes");
  refused([](nlohmann::json& j) { j["weights_bytes"] = 16; }, "weights_bytes");
  refused([](nlohmann::json& j) { j["weights_fnv1a64"] = "xyz"; }, "weights_fnv1a64");
  refused([](nlohmann::json&) {}, "obs_dim", 7);
  refused([](nlohmann::json&) {}, "num_actions", -1, 80);
  try {
    parse_checkpoint_sidecar("{ not json", "edited.json");
    ADD_FAILURE() << "accepted text that is not JSON";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("edited.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavarena
