// Replays the inputs under tests/data/fuzz/{config,sidecar,manifest} (crashes the fuzzer
// found, and hand-made edge cases) through the libFuzzer targets in fuzz/: each must be
// accepted or refused with a FileError / message, never crash or throw anything else.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#define LLVMFuzzerTestOneInput fuzz_config_one_input
#include "fuzz/fuzz_config.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_sidecar_one_input
#include "fuzz/fuzz_sidecar.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_manifest_one_input
#include "fuzz/fuzz_manifest.cpp"
#undef LLVMFuzzerTestOneInput

namespace uavarena {
namespace {

void replay(const std::string& target, int (*one_input)(const uint8_t*, size_t)) {
  const std::string dir = std::string(UAVARENA_TEST_DATA) + "/fuzz/" + target;
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    SCOPED_TRACE(e.path().string());
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    const std::string text = s.str();
    EXPECT_EQ(one_input(reinterpret_cast<const uint8_t*>(text.data()), text.size()), 0);
    ++count;
  }
  EXPECT_GT(count, 0) << "no inputs in " << dir;
}

TEST(FuzzRegression, ConfigInputs) {
  replay("config", fuzz_config_one_input);
}
TEST(FuzzRegression, SidecarInputs) {
  replay("sidecar", fuzz_sidecar_one_input);
}
TEST(FuzzRegression, ManifestInputs) {
  replay("manifest", fuzz_manifest_one_input);
}

}  // namespace
}  // namespace uavarena
