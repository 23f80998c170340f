#include "analysis/report.h"
#include "analysis/report_writer.h"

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
#include "analysis/replay.h"
#include "analysis/trajectory.h"
#include "arena/rng.h"
#include "core/atomic_file.h"
#include "league/league.h"
#include "players/policy_factory.h"

namespace uavarena {
namespace {

using namespace report_detail;

// ---- league report -----------------------------------------------------------------------

std::string weights_text(const std::vector<double>& w, const std::vector<PoolMember>& pool) {
  std::ostringstream s;
  bool any = false;
  for (size_t i = 0; i < w.size() && i < pool.size(); ++i) {
    if (w[i] < 0.005) continue;
    s << (any ? " " : "") << pool[i].id << ":" << fixed_text(w[i], 2);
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
                    fixed_text(r.epsilon_start, 2) + ", teacher " + r.teacher;
  if (r.teacher != "none")
    out += " (imitation weight " + fixed_text(r.expert_weight, 2) + " over " +
           fixed_text(100 * r.expert_decay, 0) + "% of the steps)";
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
      md << " " << fixed_text(s.payoff[i][j].mean, 3) << " ± " << fixed_text(s.payoff[i][j].se, 3)
         << " |";
    md << " " << (last ? fixed_text(weight_at(last->nash.row, i), 2) : "—") << " |\n";
  }
  md << "| **Nash** |";
  for (size_t j = 0; j < nj; ++j)
    md << " " << (last ? fixed_text(weight_at(last->nash.col, j), 2) : "—") << " |";
  md << " " << (last ? "value " + fixed_text(last->nash.value, 3) : "") << " |\n\n";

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

// Each generation's Nash strategies against fresh best responses trained after the league
// (uavarena robustness --league-generations): exploitability = what the BR takes from the
// Nash value (the collector's: Nash value minus the BR jammer's score against it; the
// jammer's: the BR collector's score minus the Nash value).
void fresh_best_response_section(const LeagueState& s, const std::string& path, ReportWriter& w,
                                 std::ostringstream& md) {
  const json r = read_json_file(path);
  if (!r.is_object() || r.value("format", "") != "uavarena-robustness" || !r.contains("players"))
    throw FileError(path + ": not a uavarena robustness result.json");
  struct Point {
    double collector = std::nan(""), collector_lo = std::nan(""), collector_hi = std::nan("");
    double jammer = std::nan(""), jammer_lo = std::nan(""), jammer_hi = std::nan("");
  };
  std::map<int, Point> by_generation;
  for (const json& p : r.at("players")) {
    const std::string label = p.value("label", "");
    for (const char* role : {"collector", "jammer"}) {
      const std::string prefix = std::string("league Nash ") + role + " g";
      if (label.rfind(prefix, 0) != 0 || !p.contains("worst_by_kind") ||
          !p["worst_by_kind"].contains("best_response"))
        continue;
      const int g = std::atoi(label.c_str() + prefix.size());
      if (g < 0 || g >= static_cast<int>(s.generations.size())) continue;
      const json& br = p["worst_by_kind"]["best_response"];
      const double v = s.generations[g].nash.value, score = br.at("score").get<double>();
      const double lo = br.at("score_ci")[0].get<double>(), hi = br.at("score_ci")[1].get<double>();
      Point& pt = by_generation[g];
      if (std::string(role) == "collector")
        pt.collector = v - score, pt.collector_lo = v - hi, pt.collector_hi = v - lo;
      else
        pt.jammer = score - v, pt.jammer_lo = lo - v, pt.jammer_hi = hi - v;
    }
  }
  md << "## Exploitability by fresh best responses\n\n"
     << "From `" << path << "`: best responses trained after the league against each "
     << "generation's Nash strategies (budget " << r.at("budgets").back().get<long long>()
     << " learner steps, " << r.at("br_seeds").get<int>() << " seed(s); the strongest is "
     << "taken), " << r.at("episodes").get<long long>() << " episodes per cell on seed "
     << r.at("eval_seed").get<unsigned long long>() << ". Collector: the Nash value minus the "
     << "BR jammer's mission score against the Nash collector; jammer: the BR collector's "
     << "score against the Nash jammer minus the Nash value. The Nash value comes from the "
     << "league's cells (another seed), so a small negative figure is noise. Intervals: the "
     << "BR cell's 95% interval.\n\n"
     << "| generation | Nash value | collector exploitability | jammer exploitability |\n"
     << "|---:|---:|---|---|\n";
  std::ostringstream dat;
  dat << "# generation collector lo hi jammer lo hi\n";
  for (const auto& [g, pt] : by_generation) {
    md << "| " << g << " | " << fixed_text(s.generations[g].nash.value, 4) << " | "
       << fixed_text(pt.collector, 3) << " [" << fixed_text(pt.collector_lo, 3) << ", "
       << fixed_text(pt.collector_hi, 3) << "] | " << fixed_text(pt.jammer, 3) << " ["
       << fixed_text(pt.jammer_lo, 3) << ", " << fixed_text(pt.jammer_hi, 3) << "] |\n";
    dat << g << " " << num(pt.collector) << " " << num(pt.collector_lo) << " "
        << num(pt.collector_hi) << " " << num(pt.jammer) << " " << num(pt.jammer_lo) << " "
        << num(pt.jammer_hi) << "\n";
  }
  if (by_generation.size() >= 2) {
    const Point& first = by_generation.begin()->second;
    const Point& last = by_generation.rbegin()->second;
    auto verdict = [](double lo_first, double hi_last) {
      return hi_last < lo_first ? "falls (the intervals are apart)"
                                : "does not fall beyond the noise (the intervals overlap)";
    };
    md << "\nFrom generation " << by_generation.begin()->first << " to "
       << by_generation.rbegin()->first << ", the collector's exploitability "
       << verdict(first.collector_lo, last.collector_hi) << "; the jammer's "
       << verdict(first.jammer_lo, last.jammer_hi) << ".\n\n";
  } else {
    md << "\nFewer than two generations have fresh best responses: no trend.\n\n";
  }
  if (by_generation.empty()) {
    w.skip("fresh_br.png: the robustness result holds no 'league Nash ... gN' players");
    return;
  }
  w.write("fresh_br.dat", dat.str());
  std::ostringstream gp;
  gp << "set title 'Exploitability by fresh best responses'\n"
     << "set xlabel 'generation'\nset ylabel 'exploitability (mission score)'\n"
     << "set xtics 1\nset grid\nset key below center horizontal\n"
     << "set offsets 0.3, 0.3, graph 0.05, graph 0.05\n"
     << "plot 'fresh_br.dat' using 1:2:3:4 with yerrorlines lw 2 pt 7 lc rgb '#31a354' "
        "title 'collector (fresh jammer BR)', \\\n"
     << "     '' using 1:5:6:7 with yerrorlines lw 2 pt 11 dt 3 lc rgb '#756bb1' "
        "title 'jammer (fresh collector BR)'\n";
  w.figure("fresh_br", 820, 520, gp.str());
  md << "![Exploitability by fresh best responses](fresh_br.png)\n\n";
}

// Does the exploitability by the next generation fall? The figures are differences of payoff
// cells, so their noise is that of a cell: about twice the typical standard error.
void exploitability_verdict(const LeagueState& s, const LeagueExploitability& ex,
                            std::ostringstream& md) {
  double se_sum = 0;
  int cells = 0;
  for (const auto& row : s.payoff)
    for (const PayoffCell& c : row) se_sum += c.se, ++cells;
  const GenerationExploitability* first = nullptr;
  const GenerationExploitability* last = nullptr;
  for (const GenerationExploitability& e : ex.generations)
    if (e.has_next) {
      if (!first) first = &e;
      last = &e;
    }
  if (first && last && first != last && cells > 0) {
    const double noise = 2 * se_sum / cells;
    auto verdict = [&](double a, double b) {
      return std::string(b < a - noise   ? "falls"
                         : b > a + noise ? "rises"
                                         : "does not move") +
             " beyond the noise";
    };
    md << "From generation " << first->generation << " to " << last->generation
       << ", the collector's exploitability by the next generation goes from "
       << fixed_text(first->collector_exploitability, 4) << " to "
       << fixed_text(last->collector_exploitability, 4) << " ("
       << verdict(first->collector_exploitability, last->collector_exploitability)
       << ") and the jammer's from " << fixed_text(first->jammer_exploitability, 4) << " to "
       << fixed_text(last->jammer_exploitability, 4) << " ("
       << verdict(first->jammer_exploitability, last->jammer_exploitability)
       << "); the noise is about twice a cell's mean standard error, " << fixed_text(noise, 4)
       << ".\n\n";
  }
}

// The Nash value, NashConv and both exploitabilities per generation (meta_game.png).
void meta_game_figure(const LeagueState& s, const std::string& dat, ReportWriter& w,
                      std::ostringstream& md) {
  w.write("meta_game.dat", dat);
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
}

// The last generation's meta-strategies as bars: collectors, a gap, jammers (meta_weights.png).
void final_meta_strategies(const LeagueState& s, ReportWriter& w, std::ostringstream& md) {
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
  md << "Exploitability by the next generation: its main member of the other role was trained "
        "against this generation's meta-strategy (and its exploiters, if any, against a member "
        "of it); what the new members take beyond the best of the pool is the exploitability "
        "(>= 0 by construction: the best of the pool and the new members), and the main "
        "member's own figure (pool's best minus the new member's, < 0 when the new member is "
        "weaker than the pool's best) is in parentheses. The last generation has no next one "
        "(`uavarena exploit --league DIR --side meta` trains one; `uavarena robustness "
        "--league-generations` trains fresh best responses for every generation).\n\n";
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
      return e.has_next ? fixed_text(x, 4) + " (" + fixed_text(own, 4) + ", " + by + ")"
                        : std::string("—");
    };
    md << "| " << g.generation << " | " << g.collectors.size() << " x " << g.jammers.size() << " | "
       << fixed_text(g.nash.value, 4) << " | " << fixed_text(g.nash_conv, 4) << " | "
       << gain(e.collector_exploitability, e.collector_br_own, e.next_jammer) << " | "
       << gain(e.jammer_exploitability, e.jammer_br_own, e.next_collector) << " | "
       << weights_text(g.collectors, s.collectors) << " | " << weights_text(g.jammers, s.jammers)
       << " |\n";
    dat << g.generation << " " << num(g.nash.value) << " " << num(g.nash_conv) << " "
        << (e.has_next ? num(e.collector_exploitability) : "?") << " "
        << (e.has_next ? num(e.jammer_exploitability) : "?") << "\n";
  }
  md << "\n";
  exploitability_verdict(s, ex, md);
  meta_game_figure(s, dat.str(), w, md);
  final_meta_strategies(s, w, md);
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
    return load_policy(member_policy(league_dir, m), m.role, s.settings.scenario,
                       member_seed(s.settings.seed, m));
  };
  std::unique_ptr<Policy> c = load(cm), j = load(jm);
  const uint64_t seed = effective_eval_seed(s.settings);
  Trajectory t = record_trajectory(s.settings.scenario, Side::single(c.get()),
                                   Side::single(j.get()), seed, options.trajectory_episode);
  const std::string title = "collector " + cm.id + " vs jammer " + jm.id +
                            " (Nash-heaviest), evaluation episode " +
                            std::to_string(options.trajectory_episode);
  w.trajectory(t, "trajectory", title);
  t.collector_label = cm.id;
  t.jammer_label = jm.id;
  w.write("replay.html", replay_page(t, title));
  const EpisodeMetrics& e = t.metrics;
  md << "Evaluation episode " << options.trajectory_episode << " (evaluation seed " << seed
     << ", the episode every payoff cell plays) of the Nash-heaviest collector **" << cm.id
     << "** (Nash weight " << fixed_text(weight_at(g.nash.row, ci), 2)
     << ") against the Nash-heaviest "
     << "jammer **" << jm.id << "** (" << fixed_text(weight_at(g.nash.col, ji), 2) << "), in the "
     << "league's scenario: " << (e.success ? "success" : "failure")
     << (e.collision ? " (collision)" : "") << (e.obstacle ? " (obstacle / left the area)" : "")
     << (e.timed_out ? " (deadline)" : "") << ", DR " << fixed_text(e.data_rate(), 3) << ", "
     << e.steps << " steps, path " << static_cast<int>(e.path_length_m)
     << " m. Blue square: departure area; green: landing area; triangles: IoT devices; red: "
     << "the jammer; dashed: T2 traffic.\n\n"
     << "![trajectory](trajectory.png)\n\n"
     << "The same episode step by step: [replay.html](replay.html) (a self-contained page; open "
     << "it in a browser, `replay.html#t=SECONDS` or `#end` at that moment).\n\n";
}

std::string member_policy_text(const PoolMember& m) {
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
     << "| scenario | " << sc.name << ": " << fixed_text(sc.size_m, 0) << " m x "
     << fixed_text(sc.size_m, 0) << " m, deadline " << fixed_text(sc.deadline_s, 0) << " s, "
     << sc.collector_count << " collector(s), " << sc.traffic_count << " T2 UAVs, " << sc.iot_count
     << " IoT devices, jammer " << fixed_text(sc.jammer_tx_power_dbm, 1) << " dBm |\n"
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
         << (m.warm_started ? "yes" : "no") << " | " << member_policy_text(m) << " | "
         << fixed_text(meta, 3) << " | " << fixed_text(nash, 3) << " | " << fixed_text(wall, 1)
         << " |\n";
    }
  }
  md << "\n";

  payoff_section(s, last, w, md);
  meta_game_section(s, w, md);
  if (!options.robustness.empty()) fresh_best_response_section(s, options.robustness, w, md);
  training_section(s, league_dir, options, w, md);
  trajectory_section(s, league_dir, options, w, md);

  md << "## Configuration\n\n<details><summary>config_ini of manifest.json (every key)</summary>"
     << "\n\n```ini\n"
     << to_ini(S) << "```\n\n</details>\n\n"
     << "Each figure's data is in NAME.dat and its gnuplot script in NAME.gp (`gnuplot NAME.gp` "
        "in this directory redraws NAME.png).\n";
  return w.finish(md.str());
}
}  // namespace uavarena
