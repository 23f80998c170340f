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

// The one fixed-point form of tables, logs and CSV cells: `precision` digits after the point
// ("0.4210"); a value that is not finite (a cell with nothing to show) is "—".
std::string fixed_text(double v, int precision);

// The one round-trip form of config files, manifests and tuner logs: the shortest text that
// reads back as the same double ("0.05", not "0.050000000000000003"), whole numbers in full
// ("20000000", not "2e+07"); "nan", "inf" and "-inf" when not finite.
std::string round_trip_text(double v);

// A CSV field: `s` as it is, or quoted (quotes doubled) when it holds a comma, a quote or a
// newline. split_csv_line reads it back.
std::string csv_field(const std::string& s);

// The fields of one CSV line (no newline), quoted fields unquoted: `a,"b,c",""""` -> a, b,c, ".
// Throws std::invalid_argument for an unterminated quote.
std::vector<std::string> split_csv_line(const std::string& line);

// The candidate closest to `word` by edit distance (insertions, deletions, substitutions and
// swaps of neighbours), if it is within a third of the word's length (at least 1, at most 3):
// "chsae" -> "chase", "iot.cuont" -> "iot.count". Empty when nothing is that close.
std::string nearest_word(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'X'?)" for nearest_word's answer, or "" when there is none.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace uavarena
