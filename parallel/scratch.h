// A rank's private working directory: a fresh directory under the system's temporary
// directory (TMPDIR), removed with its contents when it goes out of scope. Ranks other than
// the root write only here (trainings whose results go to the root, mirrored checkpoints), so
// they need no access to the root's output directory. A rank that is killed leaves it behind.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "parallel/comm.h"

namespace uavarena::parallel {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& what) {
    std::string pattern =
        (std::filesystem::temp_directory_path() /
         ("uavarena-" + what + "-rank" + std::to_string(world().rank()) + "-XXXXXX"))
            .string();
    if (!mkdtemp(pattern.data()))
      throw std::runtime_error(pattern + ": cannot create a scratch directory");
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace uavarena::parallel
