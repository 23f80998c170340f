// The one INI reader and writer. Every config file, saved run config (DIR/config.ini) and the
// league's settings go through it, so a file one command writes is a file any command reads.
//
// The format: "key = value" lines; a "[section]" line makes the keys below it
// "section.key"; keys before the first section are bare ("seed"). Lines whose first
// non-blank character is '#' or ';' are comments, as is the rest of a line from a '#' that
// follows a blank ("count = 20  # devices"). Spaces around keys and values are dropped.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace uavarena {

struct IniEntry {
  std::string key;    // "section.key", or "key" before the first section
  std::string value;  // trimmed, comment removed; may be empty
  int line = 0;       // 1-based line number in the text, for messages
};

// Parses `text`. Throws FileError naming `source` and the line of a malformed section header
// or of a line that is not "key = value" (or an empty key).
std::vector<IniEntry> parse_ini(const std::string& text, const std::string& source);

// Writes ("section.key", value) pairs as INI text: the bare keys first, then one [section] per
// section in the order of its first key, a blank line between groups. parse_ini reads it
// back to the same pairs when no value holds a newline or " #".
using IniPairs = std::vector<std::pair<std::string, std::string>>;
std::string format_ini(const IniPairs& entries);

// A run's settings: "seed" = N, then each group's keys in order (each a KeyRegistry::entries).
// Every command that saves or compares its settings writes format_ini of this.
IniPairs with_seed(uint64_t seed, std::initializer_list<IniPairs> groups);

}  // namespace uavarena
