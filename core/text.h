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

// The candidate closest to `word` by edit distance (insertions, deletions, substitutions and
// swaps of neighbours), if it is within a third of the word's length (at least 1, at most 3):
// "chsae" -> "chase", "iot.cuont" -> "iot.count". Empty when nothing is that close.
std::string nearest_word(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'X'?)" for nearest_word's answer, or "" when there is none.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace uavarena
