// A fresh, empty directory per test (named after the test and the process), removed when the
// test ends. For GoogleTest tests only.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace uavarena::test_support {

// A path in the temporary directory unique to this process ("uavarena_NAME_PID"): ctest runs
// each test case in a process of its own, two at a time, so a fixed name would be shared.
// Not created; the caller removes what it leaves.
inline std::string process_temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("uavarena_" + name + "_" + std::to_string(::getpid())))
      .string();
}

// The root of fresh_process_path's directories, removed when the test program ends.
class RemoveProcessTestRoot : public ::testing::Environment {
 public:
  static std::string root() { return process_temp_path("tests"); }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(root(), ignored);
  }
};
inline const ::testing::Environment* const kRemoveProcessTestRoot =
    ::testing::AddGlobalTestEnvironment(new RemoveProcessTestRoot);

// A path of this process that nothing occupies (a previous run's leftovers are removed) and
// nothing is created at; it lasts until the test program ends, so a fixture's directory can
// serve every test of its suite. `name` may not contain '/'.
inline std::string fresh_process_path(const std::string& name) {
  const std::filesystem::path path = std::filesystem::path(RemoveProcessTestRoot::root()) / name;
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path.parent_path());
  return path.string();
}

// A fresh_process_path made an empty directory.
inline std::string fresh_process_dir(const std::string& name) {
  const std::string path = fresh_process_path(name);
  std::filesystem::create_directories(path);
  return path;
}

// A fresh_process_path holding a copy of the directory `from`.
inline std::string fresh_copy(const std::string& from, const std::string& name) {
  const std::string path = fresh_process_path(name);
  std::filesystem::copy(from, path, std::filesystem::copy_options::recursive);
  return path;
}

struct TempDir {
  std::string path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = (std::filesystem::temp_directory_path() /
            ("uavarena_" + std::string(info->test_suite_name()) + "_" + std::to_string(::getpid()) +
             "_" + info->name()))
               .string();
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string sub(const std::string& name) const { return path + "/" + name; }
};

}  // namespace uavarena::test_support
