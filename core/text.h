// Small text helpers shared by the config, manifest and report readers.
#pragma once

#include <string>
#include <vector>

namespace uavarena {

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(const std::string& s);

// The lines of `text`, without their newlines (a final newline adds no empty line).
std::vector<std::string> split_lines(const std::string& text);

// The comma-separated items of `text`, each trimmed ("a, b,c" -> a, b, c; "" -> none).
std::vector<std::string> split_list(const std::string& text);

}  // namespace uavarena
