#include "core/ini.h"

#include "core/file_error.h"
#include "core/text.h"

namespace uavarena {
namespace {

// The line without a trailing comment: from a '#' at the start or after a blank.
std::string strip_comment(const std::string& line) {
  for (size_t i = 0; i < line.size(); ++i)
    if (line[i] == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t'))
      return line.substr(0, i);
  return line;
}

}  // namespace

std::vector<IniEntry> parse_ini(const std::string& text, const std::string& source) {
  std::vector<IniEntry> entries;
  std::string section;
  int number = 0;
  for (const std::string& raw : split_lines(text)) {
    ++number;
    const std::string trimmed = trim(raw);
    if (trimmed.empty() || trimmed[0] == ';') continue;
    const std::string line = trim(strip_comment(trimmed));
    if (line.empty()) continue;
    auto fail = [&](const std::string& what) {
      throw FileError(source + ": line " + std::to_string(number) + ": " + what + " (got '" +
                      trimmed + "')");
    };
    if (line[0] == '[') {
      if (line.back() != ']' || trim(line.substr(1, line.size() - 2)).empty())
        fail("bad section header, expected '[section]'");
      section = trim(line.substr(1, line.size() - 2));
      continue;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos) fail("expected 'key = value'");
    const std::string key = trim(line.substr(0, eq));
    if (key.empty()) fail("no key before '='");
    entries.push_back(
        {section.empty() ? key : section + "." + key, trim(line.substr(eq + 1)), number});
  }
  return entries;
}

std::string format_ini(const IniPairs& entries) {
  // Groups in the order of their first key; the bare keys ("") always first.
  std::vector<std::string> sections{""};
  auto section_of = [](const std::string& key) {
    const size_t dot = key.find('.');
    return dot == std::string::npos ? std::string() : key.substr(0, dot);
  };
  for (const auto& [key, value] : entries) {
    const std::string s = section_of(key);
    bool seen = false;
    for (const std::string& known : sections) seen = seen || known == s;
    if (!seen) sections.push_back(s);
  }
  std::string out;
  for (const std::string& s : sections) {
    std::string group;
    for (const auto& [key, value] : entries) {
      if (section_of(key) != s) continue;
      group += (s.empty() ? key : key.substr(s.size() + 1)) + " = " + value + "\n";
    }
    if (group.empty()) continue;
    if (!out.empty()) out += "\n";
    if (!s.empty()) out += "[" + s + "]\n";
    out += group;
  }
  return out;
}

IniPairs with_seed(uint64_t seed, std::initializer_list<IniPairs> groups) {
  IniPairs all{{"seed", std::to_string(seed)}};
  for (const IniPairs& group : groups) all.insert(all.end(), group.begin(), group.end());
  return all;
}

}  // namespace uavarena
