#include "analysis/report.h"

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
#include "league/league.h"
#include "players/atomic_file.h"
#include "players/policy_factory.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string fmt(double v, int precision) {
  if (!std::isfinite(v)) return "—";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

// Numbers in .dat files: short, and gnuplot reads them.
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

// Runs a shell command; returns its exit status (127: not found) and its output.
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

// A gnuplot string literal in single quotes.
std::string gp_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// ---- CSV logs ---------------------------------------------------------------------------

struct NumericCsv {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  int column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    throw FileError(path + ": header has no column '" + name + "'");
  }
  std::vector<double> values(const std::string& name) const {
    int c = column(name);
    std::vector<double> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(r[c]);
    return out;
  }
};

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(line);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// Reads a log written line by line (train.csv, eval.csv): a header, then numeric rows. A final
// line without its newline (a run killed mid-write) is dropped; anything else malformed is a
// FileError naming the file and line.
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
      char* end = nullptr;
      double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0')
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

// Trailing moving average of y over `window` entries, thinned to at most max_points points
// (the last point is always kept). Returns (index, average) pairs, from the first full window
// on (an average of the first few episodes alone spikes); with fewer entries than the window,
// the one average of them all.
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

// ---- output ------------------------------------------------------------------------------

class ReportWriter {
 public:
  explicit ReportWriter(std::string out_dir) : out_(std::move(out_dir)) {
    ensure_writable_dir(out_);
  }

  const std::string& dir() const { return out_; }
  std::string path(const std::string& name) const { return (fs::path(out_) / name).string(); }

  void write(const std::string& name, const std::string& contents) {
    write_file_atomic(path(name), contents);
    files_.files.push_back(path(name));
  }

  // Writes STEM.gp (terminal, output and `body`) and renders STEM.png with gnuplot, run in
  // the output directory so that the script names its data files relative to it. gnuplot
  // draws into a temporary file, which is then copied over STEM.png atomically.
  void figure(const std::string& stem, int width, int height, const std::string& body) {
    std::ostringstream gp;
    gp << "# " << stem << ".png: redraw with `gnuplot " << stem << ".gp` in this directory.\n"
       << "if (!exists('outfile')) outfile = '" << stem << ".png'\n"
       << "set terminal pngcairo size " << width << "," << height << " font 'sans,11'\n"
       << "set output outfile\n"
       << body;
    write(stem + ".gp", gp.str());
    const std::string tmp = stem + ".png.tmp." + std::to_string(::getpid());
    std::string output;
    int rc = run_command("cd " + shell_quote(out_) + " && gnuplot -e \"outfile='" + tmp + "'\" " +
                             shell_quote(stem + ".gp"),
                         output);
    std::error_code ignored;
    if (rc != 0) {
      fs::remove(path(tmp), ignored);
      throw FileError(path(stem + ".gp") + ": gnuplot failed (exit " + std::to_string(rc) +
                      "): " + last_lines(output, 4));
    }
    std::string png;
    try {
      png = read_file(path(tmp));
    } catch (const FileError&) {
      throw FileError(path(stem + ".gp") + ": gnuplot wrote no figure");
    }
    fs::remove(path(tmp), ignored);
    if (png.empty()) throw FileError(path(stem + ".gp") + ": gnuplot wrote an empty figure");
    write(stem + ".png", png);
  }

  void skip(const std::string& what) { files_.skipped.push_back(what); }

  // Draws a trajectory with plot_trajectory (which writes its files in place) in a staging
  // directory, then copies its files here atomically, its script pointing at the copies.
  void trajectory(const Trajectory& t, const std::string& stem, const std::string& title) {
    const std::string staging = path("." + stem + ".tmp." + std::to_string(::getpid()));
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    ensure_writable_dir(staging);
    const std::string prefix = (fs::path(staging) / stem).string();
    try {
      plot_trajectory(t, prefix, title);
      for (const char* suffix :
           {"_devices.dat", "_collectors.dat", "_jammer.dat", "_traffic.dat", ".gp", ".png"}) {
        std::string contents = read_file(prefix + suffix);
        if (std::string(suffix) == ".gp") {
          for (size_t pos = 0; (pos = contents.find(prefix, pos)) != std::string::npos;) {
            contents.replace(pos, prefix.size(), stem);
            pos += stem.size();
          }
          contents = "# " + stem + ".png: redraw with `gnuplot " + stem +
                     ".gp` in this directory.\n" + contents;
        }
        write(stem + suffix, contents);
      }
    } catch (...) {
      fs::remove_all(staging, ignored);
      throw;
    }
    fs::remove_all(staging, ignored);
  }

  ReportFiles finish(const std::string& markdown) {
    write("report.md", markdown);
    files_.markdown = path("report.md");
    return files_;
  }

 private:
  std::string out_;
  ReportFiles files_;
};

// ---- league report -----------------------------------------------------------------------

std::string weights_text(const std::vector<double>& w, const std::vector<PoolMember>& pool) {
  std::ostringstream s;
  bool any = false;
  for (size_t i = 0; i < w.size() && i < pool.size(); ++i) {
    if (w[i] < 0.005) continue;
    s << (any ? " " : "") << pool[i].id << ":" << fmt(w[i], 2);
    any = true;
  }
  return any ? s.str() : "—";
}

// Index of the largest weight; ties go to the newest member.
size_t heaviest(const std::vector<double>& w) {
  size_t best = 0;
  for (size_t i = 1; i < w.size(); ++i)
    if (w[i] >= w[best]) best = i;
  return best;
}

std::string training_label(const ResponseTraining& r) {
  std::string out = std::to_string(r.steps) + " steps, exploration from " +
                    fmt(r.epsilon_start, 2) + ", teacher " + r.teacher;
  if (r.teacher != "none")
    out += " (imitation weight " + fmt(r.expert_weight, 2) + " over " +
           fmt(100 * r.expert_decay, 0) + "% of the steps)";
  return out + ", warm start " + r.warm_start;
}

std::string payoff_label(const LeagueSettings& s) {
  return s.league.payoff == "sr" ? "success rate" : "mission score (success x DR)";
}

double weight_at(const std::vector<double>& w, size_t i) {
  return i < w.size() ? w[i] : std::nan("");
}

void payoff_section(const LeagueState& s, const GenerationRecord* last, ReportWriter& w,
                    std::ostringstream& md) {
  const size_t nc = s.payoff.size(), nj = nc ? s.payoff[0].size() : 0;
  md << "## Payoff matrix\n\n"
     << "Entry (row, column): the " << payoff_label(s.settings) << " of the collector against "
     << "the jammer, mean ± standard error over " << s.settings.league.eval_episodes
     << " episodes (common random numbers: the same episode seeds, from evaluation seed "
     << effective_eval_seed(s.settings) << ", in every cell). The jammer's payoff is the "
     << "negative. Last column and row: the Nash equilibrium of the matrix"
     << (last ? " after generation " + std::to_string(last->generation) : "") << ".\n\n";
  if (nc == 0 || nj == 0) {
    md << "The matrix is empty (no cell evaluated yet).\n\n";
    w.skip("payoff_heatmap.png: the payoff matrix is empty");
    return;
  }
  md << "| collector \\ jammer |";
  for (const PoolMember& j : s.jammers) md << " " << j.id << " |";
  md << " Nash |\n|---|";
  for (size_t j = 0; j <= nj; ++j) md << "---:|";
  md << "\n";
  for (size_t i = 0; i < nc; ++i) {
    md << "| **" << s.collectors[i].id << "** |";
    for (size_t j = 0; j < nj; ++j)
      md << " " << fmt(s.payoff[i][j].mean, 3) << " ± " << fmt(s.payoff[i][j].se, 3) << " |";
    md << " " << (last ? fmt(weight_at(last->nash.row, i), 2) : "—") << " |\n";
  }
  md << "| **Nash** |";
  for (size_t j = 0; j < nj; ++j)
    md << " " << (last ? fmt(weight_at(last->nash.col, j), 2) : "—") << " |";
  md << " " << (last ? "value " + fmt(last->nash.value, 3) : "") << " |\n\n";

  // Heatmap: x = jammer index, y = collector index (c0 on top), one grid row per collector.
  double lo = 0, hi = 1;
  for (const auto& row : s.payoff)
    for (const PayoffCell& c : row) {
      lo = std::min(lo, c.mean);
      hi = std::max(hi, c.mean);
    }
  std::ostringstream dat;
  dat << "# payoff matrix: jammer_index collector_index mean se text_colour\n";
  for (size_t i = 0; i < nc; ++i) {
    for (size_t j = 0; j < nj; ++j) {
      const double m = s.payoff[i][j].mean;
      const bool dark = (m - lo) / (hi - lo) < 0.55;  // viridis is dark at the low end
      dat << j << " " << i << " " << num(m) << " " << num(s.payoff[i][j].se) << " "
          << (dark ? 0xffffff : 0x000000) << "\n";
    }
    dat << "\n";
  }
  w.write("payoff_heatmap.dat", dat.str());
  std::ostringstream xt, yt;
  for (size_t j = 0; j < nj; ++j) xt << (j ? ", " : "") << gp_string(s.jammers[j].id) << " " << j;
  for (size_t i = 0; i < nc; ++i)
    yt << (i ? ", " : "") << gp_string(s.collectors[i].id) << " " << i;
  const int cell = nc > 8 || nj > 8 ? 60 : 84;
  const int font = nc > 8 || nj > 8 ? 8 : 10;
  std::ostringstream gp;
  gp << "set title \"Payoff matrix: collector's " << payoff_label(s.settings) << "\\n"
     << "mean ± s.e. over " << s.settings.league.eval_episodes << " episodes per cell\"\n"
     << "set xlabel 'jammer (pool member)'\nset ylabel 'collector (pool member)'\n"
     << "set cblabel " << gp_string(payoff_label(s.settings)) << "\n"
     << "set xtics (" << xt.str() << ")\nset ytics (" << yt.str() << ")\n"
     << "set xrange [-0.5:" << nj - 0.5 << "]\nset yrange [" << nc - 0.5 << ":-0.5]\n"
     << "set cbrange [" << num(lo) << ":" << num(hi) << "]\n"
     << "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21908d', 0.75 '#5dc963', "
        "1 '#fde725')\n"
     << "set tics nomirror out\nset size ratio " << num(static_cast<double>(nc) / nj) << "\n"
     << "plot 'payoff_heatmap.dat' using 1:2:3 with image notitle, \\\n"
     << "     '' using 1:2:(sprintf(\"%.2f\\n±%.2f\", $3, $4)):5 with labels tc rgb variable font "
        "'sans,"
     << font << "' notitle\n";
  w.figure("payoff_heatmap", std::max(560, static_cast<int>(nj) * cell + 260),
           std::max(480, static_cast<int>(nc) * cell + 200), gp.str());
  md << "![payoff heatmap](payoff_heatmap.png)\n\n";
}

void meta_game_section(const LeagueState& s, ReportWriter& w, std::ostringstream& md) {
  md << "## Meta-game per generation\n\n"
     << "After each generation the meta-solver (`league.meta_solver = "
     << s.settings.league.meta_solver << "`) turns the payoff matrix into meta-strategies: the "
     << "opponents of the next generation's trainings. Nash value: the collectors' value of "
     << "the zero-sum matrix game. NashConv: what the two players together gain by deviating "
     << "from the meta-strategies to best responses within the pools (0 at a Nash "
     << "equilibrium). Both are in units of the payoff (" << payoff_label(s.settings) << ").\n\n";
  if (s.generations.empty()) {
    md << "No generation completed yet.\n\n";
    w.skip("meta_game.png, meta_weights.png: no generation completed");
    return;
  }
  md << "Exploitability by a fresh best response: the next generation's member of the other "
        "role was trained against this generation's meta-strategy; what it takes beyond the best "
        "of the pool is the exploitability (>= 0 by construction: the best of the pool and the "
        "new member), and its own figure (pool's best minus the new member's, < 0 when the new "
        "member is weaker than the pool's best) is in parentheses. The last generation has no "
        "next one (`uavarena exploit --league DIR --side meta` trains one).\n\n";
  md << "| generation | pools | Nash value | NashConv | collector exploitability (own) | jammer "
        "exploitability (own) | collector meta-strategy | jammer meta-strategy |\n"
        "|---:|---:|---:|---:|---:|---:|---|---|\n";
  const LeagueExploitability ex = league_exploitability(s);
  std::ostringstream dat;
  dat << "# generation nash_value nash_conv collector_exploitability jammer_exploitability "
         "('?': no next generation)\n";
  for (size_t k = 0; k < s.generations.size(); ++k) {
    const GenerationRecord& g = s.generations[k];
    const GenerationExploitability& e = ex.generations.at(k);
    auto gain = [&](double x, double own, const std::string& by) {
      return e.has_next ? fmt(x, 4) + " (" + fmt(own, 4) + ", " + by + ")" : std::string("—");
    };
    md << "| " << g.generation << " | " << g.collectors.size() << " x " << g.jammers.size() << " | "
       << fmt(g.nash.value, 4) << " | " << fmt(g.nash_conv, 4) << " | "
       << gain(e.collector_exploitability, e.collector_br_own, e.next_jammer) << " | "
       << gain(e.jammer_exploitability, e.jammer_br_own, e.next_collector) << " | "
       << weights_text(g.collectors, s.collectors) << " | " << weights_text(g.jammers, s.jammers)
       << " |\n";
    dat << g.generation << " " << num(g.nash.value) << " " << num(g.nash_conv) << " "
        << (e.has_next ? num(e.collector_exploitability) : "?") << " "
        << (e.has_next ? num(e.jammer_exploitability) : "?") << "\n";
  }
  md << "\n";
  w.write("meta_game.dat", dat.str());
  const int last_gen = s.generations.back().generation;
  std::ostringstream gp;
  gp << "set title 'Meta-game per generation (meta-solver " << s.settings.league.meta_solver
     << ")'\n"
     << "set xlabel 'generation'\nset ylabel " << gp_string(payoff_label(s.settings)) << "\n"
     << "set xrange [-0.3:" << last_gen + 0.3 << "]\nset xtics 1\nset grid\n"
     << "set offsets 0, 0, graph 0.05, graph 0.05\n"
     << "set datafile missing '?'\n"
     << "set key below center horizontal maxcols 2\n"
     << "plot 'meta_game.dat' using 1:2 with linespoints lw 2 pt 7 lc rgb '#3182bd' "
        "title 'Nash value', \\\n"
     // Under the Nash solver the meta-strategies are the matrix's equilibrium, so their
     // NashConv is 0 by construction: only the best responses' exploitability says anything.
     << (s.settings.league.meta_solver == "nash"
             ? ""
             : "     '' using 1:3 with linespoints lw 2 pt 5 dt 2 lc rgb '#de2d26' "
               "title 'NashConv of the meta-strategies', \\\n")
     << "     '' using 1:4 with linespoints lw 2 pt 9 lc rgb '#31a354' "
        "title 'collector exploitability (fresh jammer)', \\\n"
     << "     '' using 1:5 with linespoints lw 2 pt 11 dt 3 lc rgb '#756bb1' "
        "title 'jammer exploitability (fresh collector)'\n";
  w.figure("meta_game", 820, 520, gp.str());
  md << "![Nash value and NashConv per generation](meta_game.png)\n\n";

  // Final meta-strategies as bars: collectors, a gap, jammers.
  const GenerationRecord& g = s.generations.back();
  const bool show_nash = s.settings.league.meta_solver != "nash";
  std::ostringstream wd, xt;
  wd << "# x member meta_weight nash_weight role(0 collector, 1 jammer)\n";
  int x = 0;
  for (int role = 0; role < 2; ++role) {
    const std::vector<PoolMember>& pool = role == 0 ? s.collectors : s.jammers;
    const std::vector<double>& meta = role == 0 ? g.collectors : g.jammers;
    const std::vector<double>& nash = role == 0 ? g.nash.row : g.nash.col;
    for (size_t i = 0; i < meta.size() && i < pool.size(); ++i, ++x) {
      wd << x << " " << pool[i].id << " " << num(meta[i]) << " " << num(weight_at(nash, i)) << " "
         << role << "\n";
      xt << (x ? ", " : "") << gp_string(pool[i].id) << " " << x;
    }
    if (role == 0) ++x;  // gap between the pools
  }
  w.write("meta_weights.dat", wd.str());
  std::ostringstream bp;
  bp << "set title 'Meta-strategies after generation " << g.generation << " ("
     << s.settings.league.meta_solver << "): opponent sampling weights'\n"
     << "set xlabel 'pool member'\nset ylabel 'probability'\n"
     << "set xrange [-0.7:" << x - 0.3 << "]\nset yrange [0:1.12]\n"
     << "set xtics (" << xt.str() << ")" << (x > 14 ? " rotate by -45" : "") << "\n"
     << "set grid ytics\nset style fill solid 0.85 border -1\nset boxwidth 0.7\n"
     << "set key outside below center horizontal\n"  // the weight labels reach the top
     << "plot 'meta_weights.dat' using 1:($5 == 0 ? $3 : 1/0) with boxes lc rgb '#3182bd' "
        "title 'collectors', \\\n"
     << "     '' using 1:($5 == 1 ? $3 : 1/0) with boxes lc rgb '#de2d26' title 'jammers', \\\n"
     << "     '' using 1:($3 >= 0.005 ? $3 : 1/0):(sprintf('%.2f', $3)) with labels offset 0,0.7 "
        "font 'sans,9' notitle"
     << (show_nash ? ", \\\n     '' using 1:4 with points pt 7 ps 1.3 lc rgb 'black' title "
                     "'Nash equilibrium'\n"
                   : "\n");
  w.figure("meta_weights", 820, 500, bp.str());
  md << "## Final meta-strategies\n\n"
     << "Weights of the " << s.settings.league.meta_solver << " meta-strategies after generation "
     << g.generation << (s.complete() ? " (the last)" : "")
     << (show_nash ? "; dots: the Nash equilibrium of the same matrix" : "") << ".\n\n"
     << "![meta-strategy weights](meta_weights.png)\n\n";
}

// The run directory of a trained member, "" for scripted or copied initial members.
std::string run_dir_of(const std::string& league_dir, const PoolMember& m) {
  if (m.checkpoint.empty() || m.generation == 0) return "";
  return (fs::path(league_dir) / "policies" / (m.id + ".run")).string();
}

void training_section(const LeagueState& s, const std::string& league_dir,
                      const ReportOptions& options, ReportWriter& w, std::ostringstream& md) {
  md << "## Training curves\n\n"
     << "Episode return (the shaped training reward, not the payoff) of each trained member, "
     << "moving average over " << options.moving_average << " episodes, from "
     << "`policies/<id>.run/train.csv`. Warm-started members start from their parent's "
     << "weights.\n\n";
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const std::vector<PoolMember>& pool = role == Role::kCollector ? s.collectors : s.jammers;
    const std::string stem = role == Role::kCollector ? "training_collectors" : "training_jammers";
    std::ostringstream dat;
    std::vector<std::string> names, missing;
    for (const PoolMember& m : pool) {
      const std::string run = run_dir_of(league_dir, m);
      if (run.empty()) continue;
      const std::string csv_path = (fs::path(run) / "train.csv").string();
      if (!fs::exists(csv_path)) {
        missing.push_back(m.id);
        continue;
      }
      NumericCsv csv = read_numeric_csv(csv_path, {"steps", "return"});
      if (csv.rows.empty()) {
        missing.push_back(m.id);
        continue;
      }
      std::vector<double> steps = csv.values("steps"), ret = csv.values("return");
      dat << (names.empty() ? "" : "\n\n") << "# " << m.id
          << ": steps return_moving_average (steps: the window's mean, as in report --run)\n";
      const auto ma_ret = moving_average(ret, options.moving_average, options.max_curve_points);
      const auto ma_steps = moving_average(steps, options.moving_average, options.max_curve_points);
      for (size_t k = 0; k < ma_ret.size(); ++k)
        dat << num(ma_steps[k].second) << " " << num(ma_ret[k].second) << "\n";
      names.push_back(m.id);
    }
    const std::string role_title = role == Role::kCollector ? "Collector" : "Jammer";
    if (!missing.empty()) {
      std::string list;
      for (const std::string& id : missing) list += (list.empty() ? "" : ", ") + id;
      md << role_title << "s without a training log (run dir deleted or empty): " << list
         << ".\n\n";
      w.skip(stem + ": no train.csv for " + list);
    }
    if (names.empty()) {
      md << "No " << role_name(role) << " training curve to draw.\n\n";
      w.skip(stem + ".png: no " + std::string(role_name(role)) + " training log");
      continue;
    }
    w.write(stem + ".dat", dat.str());
    std::string words;
    for (const std::string& n : names) words += (words.empty() ? "" : " ") + n;
    std::ostringstream gp;
    gp << "set title '" << role_title << " trainings in the league: episode return (moving "
       << "average of " << options.moving_average << " episodes)'\n"
       << "set xlabel 'learner steps of the member''s training'\n"
       << "set ylabel 'episode return (shaped reward)'\nset grid\n"
       << "set key outside right top title 'member'\n"
       << "names = '" << words << "'\n"
       << "plot for [i=1:words(names)] '" << stem
       << ".dat' index (i-1) using 1:2 with lines "
          "lw 2 title word(names, i)\n";
    w.figure(stem, 900, 520, gp.str());
    md << "![" << role_name(role) << " training curves](" << stem << ".png)\n\n";
  }
}

void trajectory_section(const LeagueState& s, const std::string& league_dir,
                        const ReportOptions& options, ReportWriter& w, std::ostringstream& md) {
  md << "## Trajectory\n\n";
  if (s.generations.empty() || s.collectors.empty() || s.jammers.empty()) {
    md << "No generation completed yet: no Nash equilibrium to draw.\n\n";
    w.skip("trajectory.png: no generation completed");
    return;
  }
  const GenerationRecord& g = s.generations.back();
  const PoolMember& cm = s.collectors.at(std::min(heaviest(g.nash.row), s.collectors.size() - 1));
  const PoolMember& jm = s.jammers.at(std::min(heaviest(g.nash.col), s.jammers.size() - 1));
  const size_t ci = &cm - s.collectors.data(), ji = &jm - s.jammers.data();
  // The seeds the league's Runner gives its members (matters only for scripted "random").
  auto load = [&](const PoolMember& m) {
    const uint64_t seed =
        derive_seed(s.settings.seed, 0x5000 + 2 * m.generation + (m.role == Role::kJammer));
    return load_policy(
        m.scripted.empty() ? (fs::path(league_dir) / m.checkpoint).string() : m.scripted, m.role,
        s.settings.scenario, seed);
  };
  std::unique_ptr<Policy> c = load(cm), j = load(jm);
  const uint64_t seed = effective_eval_seed(s.settings);
  Trajectory t = record_trajectory(s.settings.scenario, Side::single(c.get()),
                                   Side::single(j.get()), seed, options.trajectory_episode);
  const std::string title = "collector " + cm.id + " vs jammer " + jm.id +
                            " (Nash-heaviest), evaluation episode " +
                            std::to_string(options.trajectory_episode);
  w.trajectory(t, "trajectory", title);
  const EpisodeMetrics& e = t.metrics;
  md << "Evaluation episode " << options.trajectory_episode << " (evaluation seed " << seed
     << ", the episode every payoff cell plays) of the Nash-heaviest collector **" << cm.id
     << "** (Nash weight " << fmt(weight_at(g.nash.row, ci), 2) << ") against the Nash-heaviest "
     << "jammer **" << jm.id << "** (" << fmt(weight_at(g.nash.col, ji), 2) << "), in the "
     << "league's scenario: " << (e.success ? "success" : "failure")
     << (e.collision ? " (collision)" : "") << (e.obstacle ? " (obstacle / left the area)" : "")
     << (e.timed_out ? " (deadline)" : "") << ", DR " << fmt(e.data_rate(), 3) << ", " << e.steps
     << " steps, path " << static_cast<int>(e.path_length_m)
     << " m. Blue square: departure area; green: landing area; triangles: IoT devices; red: "
     << "the jammer; dashed: T2 traffic.\n\n"
     << "![trajectory](trajectory.png)\n\n";
}

std::string member_policy(const PoolMember& m) {
  if (!m.scripted.empty()) return "scripted " + m.scripted;
  return "`" + m.checkpoint + "`" + (m.source.empty() ? "" : " (from `" + m.source + "`)");
}

}  // namespace

void check_gnuplot() {
  std::string output;
  int rc = run_command("gnuplot -e \"set terminal pngcairo\"", output);
  if (rc == 127 || (rc != 0 && output.find("not found") != std::string::npos))
    throw FileError(
        "gnuplot: not found on PATH; the report draws its figures with gnuplot (install it: "
        "apt-get install gnuplot-nox)");
  if (rc != 0)
    throw FileError("gnuplot: cannot draw PNG figures with the pngcairo terminal (exit " +
                    std::to_string(rc) + "): " + last_lines(output, 2));
}

ReportFiles write_league_report(const std::string& league_dir, const std::string& out_dir,
                                const ReportOptions& options) {
  const LeagueState s = load_league(league_dir);
  check_gnuplot();
  ReportWriter w(out_dir);
  const LeagueSettings& S = s.settings;
  const ScenarioConfig& sc = S.scenario;
  const GenerationRecord* last = s.generations.empty() ? nullptr : &s.generations.back();

  std::ostringstream md;
  md << "# League report\n\n"
     << "League `" << league_dir << "`, written by `uavarena report --league`.\n\n";
  if (s.complete()) {
    md << "**Status:** complete: generations 0 to "
       << (last ? std::to_string(last->generation) : "?")
       << " of `league.generations = " << S.league.generations << "`.\n\n";
  } else {
    const LeagueProgress& p = *s.progress;
    md << "**Status:** in progress: generations 0 to "
       << (last ? std::to_string(last->generation) : "none") << " of " << S.league.generations
       << " done; generation " << p.generation << " in flight (new collector "
       << (!p.collectors.empty() ? p.collectors.back().id + " ready" : "training")
       << ", new jammer " << (!p.jammers.empty() ? p.jammers.back().id + " ready" : "training")
       << ", " << p.cells.size()
       << " of its cells evaluated). Only completed generations are reported.\n\n";
  }
  md << "| setting | value |\n|---|---|\n"
     << "| scenario | " << sc.name << ": " << fmt(sc.size_m, 0) << " m x " << fmt(sc.size_m, 0)
     << " m, deadline " << fmt(sc.deadline_s, 0) << " s, " << sc.collector_count
     << " collector(s), " << sc.traffic_count << " T2 UAVs, " << sc.iot_count
     << " IoT devices, jammer " << fmt(sc.jammer_tx_power_dbm, 1) << " dBm |\n"
     << "| meta-solver | " << S.league.meta_solver << " |\n"
     << "| payoff | " << payoff_label(S) << ", " << S.league.eval_episodes
     << " episodes per cell, evaluation seed " << effective_eval_seed(S) << " |\n"
     << "| training | collectors " << training_label(S.league.collector) << "; jammers "
     << training_label(S.league.jammer) << " |\n"
     << "| learner | hidden layers " << S.train.hidden << ", " << S.train.worlds << " worlds |\n"
     << "| seed | " << S.seed << " |\n\n";

  md << "## Pools\n\n"
     << "Meta-strategy and Nash weights are those after generation "
     << (last ? std::to_string(last->generation) : "—")
     << "; training wall time from the member's `summary.json`.\n\n"
     << "| id | role | generation | parent | budget (steps) | warm start | policy | "
        "meta-strategy weight | Nash weight | training wall time (s) |\n"
     << "|---|---|---:|---|---:|---|---|---:|---:|---:|\n";
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const std::vector<PoolMember>& pool = role == Role::kCollector ? s.collectors : s.jammers;
    for (size_t i = 0; i < pool.size(); ++i) {
      const PoolMember& m = pool[i];
      double meta = std::nan(""), nash = std::nan(""), wall = std::nan("");
      if (last) {
        meta = weight_at(role == Role::kCollector ? last->collectors : last->jammers, i);
        nash = weight_at(role == Role::kCollector ? last->nash.row : last->nash.col, i);
      }
      const std::string run = run_dir_of(league_dir, m);
      const std::string summary = run.empty() ? "" : (fs::path(run) / "summary.json").string();
      if (!summary.empty() && fs::exists(summary)) {
        json j = read_json_file(summary);
        if (j.is_object() && j.contains("wall_s") && j["wall_s"].is_number())
          wall = j["wall_s"].get<double>();
      }
      md << "| " << m.id << " | " << role_name(role) << " | " << m.generation << " | "
         << (m.parent.empty() ? "—" : m.parent) << " | " << m.budget_steps << " | "
         << (m.warm_started ? "yes" : "no") << " | " << member_policy(m) << " | " << fmt(meta, 3)
         << " | " << fmt(nash, 3) << " | " << fmt(wall, 1) << " |\n";
    }
  }
  md << "\n";

  payoff_section(s, last, w, md);
  meta_game_section(s, w, md);
  training_section(s, league_dir, options, w, md);
  trajectory_section(s, league_dir, options, w, md);

  md << "## Configuration\n\n<details><summary>config_ini of manifest.json (every key)</summary>"
     << "\n\n```ini\n"
     << to_ini(S) << "```\n\n</details>\n\n"
     << "Each figure's data is in NAME.dat and its gnuplot script in NAME.gp (`gnuplot NAME.gp` "
        "in this directory redraws NAME.png).\n";
  return w.finish(md.str());
}

ReportFiles write_run_report(const std::string& run_dir, const std::string& out_dir,
                             const ReportOptions& options) {
  if (!fs::is_directory(run_dir))
    throw FileError(run_dir + ": not a directory (expected a training run directory)");
  const std::string train_path = (fs::path(run_dir) / "train.csv").string();
  const std::string eval_path = (fs::path(run_dir) / "eval.csv").string();
  const std::string summary_path = (fs::path(run_dir) / "summary.json").string();
  const std::string config_path = (fs::path(run_dir) / "config.ini").string();
  if (!fs::exists(train_path))
    throw FileError(train_path + ": missing (is " + run_dir + " a training run directory?)");
  NumericCsv train = read_numeric_csv(train_path, {"steps", "return", "success", "dr"});
  NumericCsv eval;
  const bool have_eval = fs::exists(eval_path);
  if (have_eval) eval = read_numeric_csv(eval_path, {"steps", "wall_s", "sr", "dr", "cr"});
  json summary;
  const bool have_summary = fs::exists(summary_path);
  if (have_summary) {
    summary = read_json_file(summary_path);
    if (!summary.is_object()) throw FileError(summary_path + ": not a JSON object");
    for (const char* key : {"steps", "episodes", "wall_s"})
      if (!summary.contains(key) || !summary[key].is_number())
        throw FileError(summary_path + ": field '" + std::string(key) +
                        "' missing or not a number");
    if (!summary.contains("time_breakdown_s") || !summary["time_breakdown_s"].is_object())
      throw FileError(summary_path + ": field 'time_breakdown_s' missing or not an object");
    if (summary.contains("final_eval") && !summary["final_eval"].is_null() &&
        !summary["final_eval"].is_object())
      throw FileError(summary_path + ": field 'final_eval' is neither an object nor null");
  }
  std::string config_ini;
  std::map<std::string, std::string> config;  // section.key -> value (for the heading)
  if (fs::exists(config_path)) {
    config_ini = read_file(config_path);
    std::istringstream in(config_ini);
    std::string section;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] == '[' && line.back() == ']') {
        section = line.substr(1, line.size() - 2);
      } else if (size_t eq = line.find('='); eq != std::string::npos) {
        auto trim = [](std::string t) {
          t.erase(0, t.find_first_not_of(" \t"));
          t.erase(t.find_last_not_of(" \t\r") + 1);
          return t;
        };
        config[(section.empty() ? "" : section + ".") + trim(line.substr(0, eq))] =
            trim(line.substr(eq + 1));
      }
    }
  }
  check_gnuplot();
  ReportWriter w(out_dir);

  std::string role = have_summary && summary.contains("role") && summary["role"].is_string()
                         ? summary["role"].get<std::string>()
                         : (config.count("train.role") ? config["train.role"] : "?");
  std::ostringstream md;
  md << "# Training run report\n\n"
     << "Run `" << run_dir << "`, written by `uavarena report --run`.\n\n"
     << "| | |\n|---|---|\n"
     << "| role | " << role << " |\n"
     << "| scenario | " << (config.count("scenario.name") ? config["scenario.name"] : "?")
     << (config.count("iot.count") ? ", " + config["iot.count"] + " IoT devices" : "")
     << (config.count("traffic.count") ? ", " + config["traffic.count"] + " T2 UAVs" : "")
     << " |\n";
  if (have_summary) {
    md << "| status | finished (`summary.json`) |\n"
       << "| learner steps | " << fmt(summary["steps"].get<double>(), 0) << " |\n"
       << "| episodes | " << fmt(summary["episodes"].get<double>(), 0) << " |\n";
    if (summary.contains("updates") && summary["updates"].is_number())
      md << "| gradient updates | " << fmt(summary["updates"].get<double>(), 0) << " |\n";
    md << "| wall time | " << fmt(summary["wall_s"].get<double>(), 1) << " s ("
       << fmt(summary["wall_s"].get<double>() / 60, 1) << " min) |\n\n";
  } else {
    md << "| status | unfinished: no `summary.json` (still training, or killed: `uavarena train "
          "--resume` continues it) |\n"
       << "| learner steps | "
       << fmt(train.rows.empty() ? 0 : train.rows.back()[train.column("steps")], 0)
       << " (last finished episode) |\n"
       << "| episodes | " << train.rows.size() << " |\n\n";
  }

  md << "## Final evaluation\n\n";
  if (have_summary && summary.contains("final_eval") && summary["final_eval"].is_object()) {
    const json& e = summary["final_eval"];
    md << "Held-out episodes of the greedy policy after training";
    if (e.contains("episodes") && e["episodes"].is_number())
      md << " (" << fmt(e["episodes"].get<double>(), 0) << " episodes)";
    md << ", from `summary.json`; 95% intervals (Wilson for rates, bootstrap for DR, APL and the "
          "score).";
    if (role == "jammer")
      md << " For a jammer, `score` is its own view: 1 − the collector's mission score.";
    md << "\n\n| metric | value | 95% interval |\n|---|---:|---|\n";
    const std::vector<std::pair<std::string, std::string>> named = {
        {"sr", "SR (success rate)"},
        {"dr", "DR (data collection rate, successful missions)"},
        {"cr", "CR (collision rate)"},
        {"apl", "APL (average path length, m)"},
        {"score", role == "jammer" ? "score (jammer's view: 1 − mission score)"
                                   : "mission score (success x DR)"},
        {"obstacle_rate", "obstacle / out-of-area rate"},
        {"timeout_rate", "timeout rate"},
        {"mean_sinr_db", "mean SINR while associated (dB)"},
        {"mean_return", "mean episode return"}};
    std::vector<std::string> shown;
    auto row = [&](const std::string& key, const std::string& label) {
      if (e.contains(key) && e[key].is_null()) {  // undefined (DR, APL without a success)
        md << "| " << label << " | n/a | |\n";
        shown.push_back(key);
        shown.push_back(key + "_ci");
        return;
      }
      if (!e.contains(key) || !e[key].is_number()) return;
      md << "| " << label << " | " << fmt(e[key].get<double>(), key == "apl" ? 1 : 3) << " | ";
      const std::string ci = key + "_ci";
      if (e.contains(ci) && e[ci].is_array() && e[ci].size() == 2 && e[ci][0].is_number() &&
          e[ci][1].is_number()) {
        const double v = e[key].get<double>();
        double lo = e[ci][0].get<double>(), hi = e[ci][1].get<double>();
        // A jammer's summary.json may hold the collector's score interval next to its own
        // flipped score; show the interval of the value in the row.
        const bool flipped = role == "jammer" && key == "score" && !(lo <= v && v <= hi) &&
                             1 - hi <= v && v <= 1 - lo;
        if (flipped) std::tie(lo, hi) = std::make_pair(1 - hi, 1 - lo);
        md << fmt(lo, key == "apl" ? 1 : 3) << " – " << fmt(hi, key == "apl" ? 1 : 3)
           << (flipped ? " (1 − the stored `score_ci`)" : "");
      }
      md << " |\n";
      shown.push_back(key);
      shown.push_back(ci);
    };
    for (const auto& [key, label] : named) row(key, label);
    for (const auto& [key, value] : e.items())
      if (value.is_number() && key != "episodes" &&
          std::find(shown.begin(), shown.end(), key) == shown.end())
        row(key, key);
    md << "\n";
  } else {
    md << (have_summary ? "`summary.json` holds no final evaluation (`final_eval` is null).\n\n"
                        : "No `summary.json` yet.\n\n");
  }

  md << "## Time breakdown\n\n";
  if (have_summary) {
    const json& t = summary["time_breakdown_s"];
    double total = t.contains("this_session_total") && t["this_session_total"].is_number()
                       ? t["this_session_total"].get<double>()
                       : summary["wall_s"].get<double>();
    md << "Wall time of this session (a resumed run reports its last session), from "
          "`summary.json`.\n\n| phase | time (s) | share |\n|---|---:|---:|\n";
    double sum = 0;
    for (const auto& [key, value] : t.items()) {
      if (key == "this_session_total" || !value.is_number()) continue;
      const double v = value.get<double>();
      sum += v;
      std::string label = key;
      std::replace(label.begin(), label.end(), '_', ' ');
      md << "| " << label << " | " << fmt(v, 1) << " | "
         << (total > 0 ? fmt(100 * v / total, 1) + " %" : "—") << " |\n";
    }
    if (total - sum > 0.05)
      md << "| other (loop, logging) | " << fmt(total - sum, 1) << " | "
         << fmt(100 * (total - sum) / total, 1) << " % |\n";
    md << "| **total** | **" << fmt(total, 1) << "** | 100 % |\n\n";
  } else {
    md << "No `summary.json` yet.\n\n";
  }

  md << "## Held-out evaluations during training\n\n";
  if (have_eval && !eval.rows.empty()) {
    const int steps = eval.column("steps"), wall = eval.column("wall_s"), sr = eval.column("sr"),
              dr = eval.column("dr"), cr = eval.column("cr");
    const int apl = std::find(eval.header.begin(), eval.header.end(), "apl") != eval.header.end()
                        ? eval.column("apl")
                        : -1;
    std::ostringstream dat;
    dat << "# steps wall_min sr dr cr\n";
    md << "From `eval.csv`: the greedy policy on held-out seeds every `train.eval_every` steps.\n\n"
       << "| steps | wall time (min) | SR | DR | CR |" << (apl >= 0 ? " APL (m) |" : "") << "\n"
       << "|---:|---:|---:|---:|---:|" << (apl >= 0 ? "---:|" : "") << "\n";
    for (const auto& r : eval.rows) {
      dat << num(r[steps]) << " " << num(r[wall] / 60) << " " << num(r[sr]) << " " << num(r[dr])
          << " " << num(r[cr]) << "\n";
      md << "| " << fmt(r[steps], 0) << " | " << fmt(r[wall] / 60, 1) << " | " << fmt(r[sr], 3)
         << " | " << fmt(r[dr], 3) << " | " << fmt(r[cr], 3) << " |"
         << (apl >= 0 ? " " + fmt(r[apl], 0) + " |" : "") << "\n";
    }
    md << "\n";
    w.write("eval.dat", dat.str());
    for (int by_steps = 0; by_steps < 2; ++by_steps) {
      const std::string stem = by_steps ? "eval_vs_steps" : "eval_vs_wall";
      const std::string x = by_steps ? "1" : "2";
      std::ostringstream gp;
      gp << "set title 'Held-out evaluation of the " << role << " during training'\n"
         << "set xlabel '" << (by_steps ? "learner steps" : "wall time (min)") << "'\n"
         << "set ylabel 'rate (fraction of episodes)'\nset yrange [0:1.05]\nset grid\n"
         << "set format x '%.0f'\n"
         << "set key outside below center horizontal\n"  // under the x label, not on it
         << "plot 'eval.dat' using " << x << ":3 with linespoints lw 2 pt 7 lc rgb '#3182bd' "
         << "title 'SR (success)', \\\n"
         << "     '' using " << x << ":4 with linespoints lw 2 pt 5 lc rgb '#31a354' "
         << "title 'DR (data, successful missions)', \\\n"
         << "     '' using " << x << ":5 with linespoints lw 2 pt 9 lc rgb '#de2d26' "
         << "title 'CR (collision)'\n";
      w.figure(stem, 860, 520, gp.str());
    }
    md << "![SR, DR, CR against wall time](eval_vs_wall.png)\n\n"
       << "![SR, DR, CR against learner steps](eval_vs_steps.png)\n\n";
  } else {
    md << (have_eval ? "`eval.csv` holds no evaluation (none was due: `train.eval_every`).\n\n"
                     : "No `eval.csv`.\n\n");
    w.skip("eval_vs_wall.png, eval_vs_steps.png: no evaluation in eval.csv");
  }

  md << "## Episode return\n\n";
  if (!train.rows.empty()) {
    const int window = options.moving_average;
    std::vector<double> steps = train.values("steps"), ret = train.values("return"),
                        success = train.values("success"), dr = train.values("dr");
    auto ma_ret = moving_average(ret, window, options.max_curve_points);
    auto ma_sr = moving_average(success, window, options.max_curve_points);
    auto ma_dr = moving_average(dr, window, options.max_curve_points);
    // x is the window's mean learner step too: the worlds start together, so episodes end in
    // waves, and the step of each window's last episode would draw the waves as stairs.
    auto ma_steps = moving_average(steps, window, options.max_curve_points);
    std::ostringstream dat;
    dat << "# steps return_ma success_ma dr_ma (moving averages over " << window
        << " episodes; steps: the window's mean)\n";
    for (size_t k = 0; k < ma_ret.size(); ++k)
      dat << num(ma_steps[k].second) << " " << num(ma_ret[k].second) << " " << num(ma_sr[k].second)
          << " " << num(ma_dr[k].second) << "\n";
    w.write("return.dat", dat.str());
    std::ostringstream gp;
    gp << "set title 'Training episodes of the " << role << ": return, moving average of " << window
       << " episodes'\n"
       << "set xlabel 'learner steps'\nset ylabel 'episode return (shaped reward)'\nset grid\n"
       << "set format x '%.0f'\n"
       << "plot 'return.dat' using 1:2 with lines lw 2 lc rgb '#3182bd' notitle\n";
    w.figure("return", 860, 500, gp.str());
    md << train.rows.size() << " training episodes in `train.csv` (exploring behaviour policy, "
       << "shaped reward). Last " << std::min<size_t>(window, train.rows.size())
       << " episodes: return " << fmt(ma_ret.back().second, 2) << ", success rate "
       << fmt(ma_sr.back().second, 3) << ", DR " << fmt(ma_dr.back().second, 3) << ".\n\n"
       << "![episode return](return.png)\n\n";
  } else {
    md << "`train.csv` holds no finished episode yet.\n\n";
    w.skip("return.png: no episode in train.csv");
  }

  if (!config_ini.empty())
    md << "## Configuration\n\n<details><summary>config.ini of the run</summary>\n\n```ini\n"
       << config_ini << (config_ini.back() == '\n' ? "" : "\n") << "```\n\n</details>\n\n";
  md << "Each figure's data is in NAME.dat and its gnuplot script in NAME.gp (`gnuplot NAME.gp` "
        "in this directory redraws NAME.png).\n";
  return w.finish(md.str());
}

}  // namespace uavarena
