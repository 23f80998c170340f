#include "analysis/report_writer.h"

#include <limits>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "analysis/exploit.h"
#include "analysis/trajectory.h"
#include "arena/rng.h"
#include "core/atomic_file.h"
#include "league/league.h"
#include "players/policy_factory.h"

namespace uavarena::report_detail {

std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int run_command(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = ::popen((command + " 2>&1 </dev/null").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) output.append(buf, n);
  int status = ::pclose(pipe);
  if (status == -1) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string last_lines(const std::string& text, int count) {
  size_t pos = text.size();
  while (pos > 0 && text[pos - 1] == '\n') --pos;
  size_t end = pos;
  for (int k = 0; k < count && pos > 0; ++k) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) {
      pos = 0;
      break;
    }
  }
  return text.substr(pos == 0 ? 0 : pos + 1, end - (pos == 0 ? 0 : pos + 1));
}

std::string gp_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(line);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

NumericCsv read_numeric_csv(const std::string& path, const std::vector<std::string>& required) {
  NumericCsv csv;
  csv.path = path;
  std::string text = read_file(path);
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t nl = text.find('\n', start);
    if (nl == std::string::npos) break;  // partial last line
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  if (lines.empty()) throw FileError(path + ": empty (no header line)");
  csv.header = split(lines[0], ',');
  for (const std::string& r : required) csv.column(r);
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    std::vector<std::string> fields = split(lines[i], ',');
    if (fields.size() != csv.header.size())
      throw FileError(path + ": line " + std::to_string(i + 1) + ": " +
                      std::to_string(fields.size()) + " fields, the header has " +
                      std::to_string(csv.header.size()));
    std::vector<double> row;
    for (const std::string& f : fields) {
      if (f.empty()) {  // a missing value: an undefined metric (DR without a success)
        row.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      char* end = nullptr;
      double v = std::strtod(f.c_str(), &end);
      if (*end != '\0')
        throw FileError(path + ": line " + std::to_string(i + 1) + ": '" + f + "' is not a number");
      row.push_back(v);
    }
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

json read_json_file(const std::string& path) {
  try {
    return json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw FileError(path + ": not valid JSON (truncated or edited?): " + e.what());
  }
}

std::vector<std::pair<size_t, double>> moving_average(const std::vector<double>& y, int window,
                                                      int max_points) {
  std::vector<std::pair<size_t, double>> out;
  const size_t n = y.size();
  if (n == 0) return out;
  const size_t stride = std::max<size_t>(1, (n + max_points - 1) / std::max(1, max_points));
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    sum += y[i];
    if (i >= static_cast<size_t>(window)) sum -= y[i - window];
    const size_t count = std::min<size_t>(i + 1, window);
    if (count < static_cast<size_t>(window) && i + 1 < n) continue;
    if ((i + 1) % stride == 0 || i + 1 == n) out.emplace_back(i, sum / count);
  }
  return out;
}

}  // namespace uavarena::report_detail
