// The message of the FileError that `run` throws, or "(no error)": for tests that check what
// a reader says about bad input.
#pragma once

#include <string>

#include "core/file_error.h"

namespace uavarena {

template <typename Run>
std::string file_error_message(Run run) {
  try {
    run();
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace uavarena
