#include "core/invocation.h"

#include "source_commit.h"  // generated in the build directory (CMakeLists.txt)

namespace uavarena {
namespace {

std::vector<std::string>& args() {
  static std::vector<std::string> recorded;
  return recorded;
}

std::string shell_quoted(const std::string& arg) {
  if (!arg.empty() &&
      arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                            "_-+=./,:@%") == std::string::npos)
    return arg;
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void record_command_line(int argc, const char* const* argv) {
  args().assign(argv, argv + argc);
}

const std::vector<std::string>& command_line_args() {
  return args();
}

std::string command_line() {
  std::string line;
  for (const std::string& a : args()) line += (line.empty() ? "" : " ") + shell_quoted(a);
  return line;
}

const char* source_commit() {
  return UAVARENA_SOURCE_COMMIT;
}

}  // namespace uavarena
