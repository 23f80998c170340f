// Replays the inputs under tests/data/fuzz/scn (crashes and hangs the fuzzer found, and
// hand-made edge cases) through the libFuzzer target fuzz/fuzz_scn.cpp: each must parse or
// be refused with a message, without a crash (and, in the sanitizer build, without an
// ASan / UBSan report).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#define LLVMFuzzerTestOneInput fuzz_scn_one_input
#include "fuzz/fuzz_scn.cpp"
#undef LLVMFuzzerTestOneInput

namespace uavarena {
namespace {

std::vector<std::string> inputs(const std::string& target) {
  std::vector<std::string> paths;
  const std::string dir = std::string(UAVARENA_TEST_DATA) + "/fuzz/" + target;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) paths.push_back(e.path().string());
  return paths;
}

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FuzzRegression, ScnInputs) {
  std::vector<std::string> paths = inputs("scn");
  EXPECT_FALSE(paths.empty());
  for (const std::string& p : paths) {
    SCOPED_TRACE(p);
    const std::string text = contents(p);
    EXPECT_EQ(fuzz_scn_one_input(reinterpret_cast<const uint8_t*>(text.data()), text.size()), 0);
  }
}

}  // namespace
}  // namespace uavarena
