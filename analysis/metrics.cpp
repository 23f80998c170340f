#include "analysis/metrics.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace uavarena {

MetricSummary summarize(const std::vector<EpisodeMetrics>& episodes, uint64_t bootstrap_seed) {
  MetricSummary s;
  s.episodes = static_cast<int>(episodes.size());
  std::vector<double> dr, apl, score;
  int collisions = 0, obstacles = 0, timeouts = 0, assoc_steps = 0, jammer_collisions = 0;
  double sinr_sum = 0, ret = 0;
  for (const EpisodeMetrics& m : episodes) {
    score.push_back(m.mission_score());
    collisions += m.collision;
    obstacles += m.obstacle;
    timeouts += m.timed_out;
    jammer_collisions += m.jammer_collided;
    sinr_sum += m.sinr_db_sum;
    assoc_steps += m.associated_steps;
    ret += m.return_collector;
    if (!m.success) continue;
    ++s.successes;
    dr.push_back(m.data_rate());
    apl.push_back(m.path_length_m);
  }
  if (s.episodes == 0) return s;
  s.sr = static_cast<double>(s.successes) / s.episodes;
  s.cr = static_cast<double>(collisions) / s.episodes;
  s.sr_ci = wilson_interval(s.successes, s.episodes);
  s.cr_ci = wilson_interval(collisions, s.episodes);
  s.obstacle_rate = static_cast<double>(obstacles) / s.episodes;
  s.timeout_rate = static_cast<double>(timeouts) / s.episodes;
  s.jammer_collision_rate = static_cast<double>(jammer_collisions) / s.episodes;
  s.jammer_collision_ci = wilson_interval(jammer_collisions, s.episodes);
  s.score = sample_mean(score);
  s.score_ci = bootstrap_mean_interval(score, bootstrap_seed);
  if (!dr.empty()) {
    s.dr = sample_mean(dr);
    s.dr_ci = bootstrap_mean_interval(dr, bootstrap_seed + 1);
    s.apl = sample_mean(apl);
    s.apl_ci = bootstrap_mean_interval(apl, bootstrap_seed + 2);
  }
  s.mean_sinr_db =
      assoc_steps > 0 ? sinr_sum / assoc_steps : std::numeric_limits<double>::quiet_NaN();
  s.mean_return = ret / s.episodes;
  return s;
}

std::string to_json(const MetricSummary& s) {
  auto pair = [](const Interval& i) { return nlohmann::json::array({i.lo, i.hi}); };
  nlohmann::json j;
  j["episodes"] = s.episodes;
  j["sr"] = s.sr;
  j["sr_ci"] = pair(s.sr_ci);
  // DR and APL are means over successful missions: without one they are undefined (null),
  // not a certain zero.
  const bool any_success = s.successes > 0;
  j["dr"] = any_success ? nlohmann::json(s.dr) : nlohmann::json(nullptr);
  j["dr_ci"] = any_success ? pair(s.dr_ci) : nlohmann::json(nullptr);
  j["cr"] = s.cr;
  j["cr_ci"] = pair(s.cr_ci);
  j["apl"] = any_success ? nlohmann::json(s.apl) : nlohmann::json(nullptr);
  j["apl_ci"] = any_success ? pair(s.apl_ci) : nlohmann::json(nullptr);
  j["score"] = s.score;
  j["score_ci"] = pair(s.score_ci);
  j["obstacle_rate"] = s.obstacle_rate;
  j["timeout_rate"] = s.timeout_rate;
  j["jammer_collision_rate"] = s.jammer_collision_rate;
  j["jammer_collision_ci"] = pair(s.jammer_collision_ci);
  j["mean_sinr_db"] =
      std::isnan(s.mean_sinr_db) ? nlohmann::json(nullptr) : nlohmann::json(s.mean_sinr_db);
  j["mean_return"] = s.mean_return;
  return j.dump();
}

std::string to_text(const MetricSummary& s, bool with_jammer) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(4);
  const bool any_success = s.successes > 0;
  auto interval = [&](const Interval& ci) {
    std::ostringstream t;
    t.setf(std::ios::fixed);
    t.precision(o.precision());
    t << "  [" << ci.lo << ", " << ci.hi << "]";
    return t.str();
  };
  o << "episodes " << s.episodes << "; [lo, hi] are 95% intervals (Wilson for rates, "
    << "percentile bootstrap for means)\n"
    << "SR   " << s.sr << interval(s.sr_ci)
    << "  success: landed before the deadline, no collision\n";
  if (any_success)
    o << "DR   " << s.dr << interval(s.dr_ci)
      << "  data collected / available, successful missions\n";
  else
    o << "DR   n/a (no successful mission)\n";
  o << "CR   " << s.cr << interval(s.cr_ci) << "  collision with a UAV\n";
  o.precision(1);
  if (any_success)
    o << "APL  " << s.apl << " m" << interval(s.apl_ci) << "  path length, successful missions\n";
  else
    o << "APL  n/a (no successful mission)\n";
  o.precision(4);
  o << "score " << s.score << interval(s.score_ci)
    << "  mission score: DR of a successful mission, else 0 (the league's payoff)\n"
    << "obstacle/out-of-area " << s.obstacle_rate << ", timed out " << s.timeout_rate << "\n";
  if (with_jammer)
    o << "jammer collided " << s.jammer_collision_rate << interval(s.jammer_collision_ci)
      << "  episodes whose jammer crashed\n";
  o.precision(2);
  if (std::isnan(s.mean_sinr_db))
    o << "mean SINR while associated n/a (never associated)\n";
  else
    o << "mean SINR while associated " << s.mean_sinr_db << " dB\n";
  return o.str();
}

}  // namespace uavarena
