// The one error type for files: used by every layer that reads or writes one.
#pragma once

#include <stdexcept>

namespace uavarena {

// Thrown for a file that cannot be written or read, or whose content is invalid. The message
// names the file and the problem; the CLI turns it into exit code 2.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace uavarena
