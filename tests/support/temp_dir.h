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
