// What started this process, for the provenance that files record (checkpoint sidecars):
// the command line as the binary received it, and the source commit the binary was built
// from. The binary records its argv once at start (cli/main.cpp); a process that never does
// (the Python module, the unit tests) reports an empty command line.
#pragma once

#include <string>
#include <vector>

namespace uavarena {

void record_command_line(int argc, const char* const* argv);
// The recorded arguments, and the same joined into one line that a POSIX shell reads back
// into them (arguments with characters a shell would interpret are single-quoted).
const std::vector<std::string>& command_line_args();
std::string command_line();
// The checkout's commit (12 hex digits; "+changes" when the tree differed from it), or
// "unknown" outside git (cmake/source_commit.cmake).
const char* source_commit();

}  // namespace uavarena
