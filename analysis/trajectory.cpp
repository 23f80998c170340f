#include "analysis/trajectory.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace uavarena {

namespace {

// Appends world w's state (after its last step) to t.
void record_frame(const World& w, Trajectory& t) {
  for (int i = 0; i < w.collector_count(); ++i)
    t.collectors[i].push_back(w.collectors()[i].position);
  if (w.has_jammer()) t.jammer.push_back(w.jammer().position);
  for (int i = 0; i < w.traffic().count(); ++i) t.traffic[i].push_back(w.traffic().position(i));
  TrajectoryFrame f;
  f.time_s = w.time_s();
  f.jammer_flying = w.jammer_active();
  for (const Device& d : w.devices()) {
    f.remaining_bits.push_back(d.remaining_bits);
    f.bits_collected += d.initial_bits - d.remaining_bits;  // as the world sums its metric
  }
  for (int i = 0; i < w.collector_count(); ++i) {
    f.collector_status.push_back(w.collectors()[i].status);
    f.links.push_back(
        {w.collector_link_device(i), w.collector_link_sinr_db(i), w.collector_link_snr_db(i)});
    f.collector_terms.push_back(w.collector_terms(i));
    f.collector_rewards.push_back(w.collector_step(i).reward);
  }
  f.jammer_terms = w.jammer_terms();
  f.jammer_reward = w.jammer_step().reward;
  t.frames.push_back(std::move(f));
}

}  // namespace

Trajectory record_trajectory(const ScenarioConfig& config, const Side& collector,
                             const Side& jammer, uint64_t seed, int64_t episode) {
  Trajectory t;
  t.config = config;
  t.seed = seed;
  t.episode = episode;
  // One world playing exactly `episode`: a VecWorld of episode+1 worlds would, but a single
  // world with the episode's seed is the same episode (seeds depend only on the number).
  VecWorld env(config, 1, 1, collector_spec(config), jammer_spec(config));
  Rollout rollout(env, collector, jammer);
  rollout.reset(seed, -1);
  // Skip to the requested episode number: world 0 of 1 plays 0, 1, 2, ...
  while (env.episode_of(0) < episode) rollout.step();
  // A copy of the world, stepped with the rollout's actions, is the same episode; unlike the
  // VecWorld's world, which resets when the episode ends, it keeps the final state.
  World w = env.world(0);
  t.devices = w.devices();
  t.polygons = w.polygons();
  t.circles = w.circles();
  t.collectors.assign(w.collector_count(), {});
  t.traffic.assign(w.traffic().count(), {});
  record_frame(w, t);
  for (;;) {
    rollout.step();
    w.step(rollout.collector_actions().data(), rollout.jammer_actions()[0]);
    record_frame(w, t);
    if (!env.finished().empty()) {
      t.metrics = env.finished().front().metrics;
      break;
    }
  }
  return t;
}

const char* status_name(UavStatus s) {
  switch (s) {
    case UavStatus::kFlying:
      return "flying";
    case UavStatus::kArrived:
      return "arrived";
    case UavStatus::kCollided:
      return "collided";
    case UavStatus::kHitObstacle:
      return "obstacle";
    case UavStatus::kOutOfBounds:
      return "out_of_bounds";
    case UavStatus::kTimedOut:
      return "timed_out";
  }
  return "?";
}

namespace {

// v rounded to 1 / per_unit: dividing by the integer gives the double nearest the decimal,
// which JSON then prints short.
double rounded(double v, double per_unit) {
  return std::round(v * per_unit) / per_unit;
}

nlohmann::json point(const Vec2& p) {
  return nlohmann::json::array({rounded(p.x(), 100), rounded(p.y(), 100)});
}

template <size_t N>
nlohmann::json terms_json(const std::array<double, N>& terms) {
  nlohmann::json out = nlohmann::json::array();
  for (double v : terms) out.push_back(rounded(v, 1e6));
  return out;
}

nlohmann::json frame_json(const Trajectory& t, size_t k) {
  const TrajectoryFrame& f = t.frames[k];
  nlohmann::json j;
  j["t"] = f.time_s;
  j["collectors"] = nlohmann::json::array();
  for (const auto& path : t.collectors) j["collectors"].push_back(point(path[k]));
  j["status"] = nlohmann::json::array();
  for (UavStatus s : f.collector_status) j["status"].push_back(status_name(s));
  j["jammer"] = t.jammer.empty() ? nlohmann::json(nullptr) : point(t.jammer[k]);
  j["jammer_flying"] = f.jammer_flying;
  j["traffic"] = nlohmann::json::array();
  for (const auto& path : t.traffic) j["traffic"].push_back(point(path[k]));
  j["remaining"] = nlohmann::json::array();
  for (double b : f.remaining_bits) j["remaining"].push_back(rounded(b, 1));
  j["links"] = nlohmann::json::array();
  for (const TrajectoryLink& l : f.links)
    j["links"].push_back(l.device < 0 ? nlohmann::json(nullptr)
                                      : nlohmann::json{{"device", l.device},
                                                       {"sinr_db", rounded(l.sinr_db, 100)},
                                                       {"snr_db", rounded(l.snr_db, 100)}});
  j["collector_terms"] = nlohmann::json::array();
  for (const auto& terms : f.collector_terms) j["collector_terms"].push_back(terms_json(terms));
  j["collector_rewards"] = nlohmann::json::array();
  for (double r : f.collector_rewards) j["collector_rewards"].push_back(rounded(r, 1e6));
  j["jammer_terms"] = terms_json(f.jammer_terms);
  j["jammer_reward"] = rounded(f.jammer_reward, 1e6);
  j["collected"] = rounded(f.bits_collected, 1);
  return j;
}

nlohmann::json scenario_json(const ScenarioConfig& c) {
  return {{"name", c.name},
          {"size_m", c.size_m},
          {"departure_size_m", c.departure_size_m},
          {"landing_size_m", c.landing_size_m},
          {"step_s", c.step_s},
          {"deadline_s", c.deadline_s},
          {"sinr_threshold_db", c.sinr_threshold_db},
          {"jammer_range_m", c.reward.jammer_range_m},
          {"collector_radius_m", c.collector.radius_m},
          {"traffic_radius_m", c.traffic_radius_m},
          {"traffic_max_speed_mps", c.traffic_max_speed_mps},
          {"has_jammer", c.has_jammer()}};
}

}  // namespace

std::string trajectory_json(const Trajectory& t) {
  nlohmann::json j;
  j["format"] = "uavarena-episode/1";
  j["collector"] = t.collector_label;
  j["jammer"] = t.jammer_label;
  j["seed"] = t.seed;
  j["episode"] = t.episode;
  j["scenario"] = scenario_json(t.config);
  j["devices"] = nlohmann::json::array();
  for (const Device& d : t.devices)
    j["devices"].push_back({{"x", rounded(d.position.x(), 100)},
                            {"y", rounded(d.position.y(), 100)},
                            {"group", d.group},
                            {"bits", rounded(d.initial_bits, 1)}});
  j["buildings"] = nlohmann::json::array();
  for (const Polygon& p : t.polygons) {
    nlohmann::json poly = nlohmann::json::array();
    for (const Vec2& v : p.vertices) poly.push_back(point(v));
    j["buildings"].push_back(poly);
  }
  j["nofly"] = nlohmann::json::array();
  for (const Circle& z : t.circles)
    j["nofly"].push_back({rounded(z.center.x(), 100), rounded(z.center.y(), 100), z.radius_m});
  j["collector_terms"] = nlohmann::json::array();
  for (int k = 0; k < kCollectorTermCount; ++k)
    j["collector_terms"].push_back(collector_term_name(k));
  j["jammer_terms"] = nlohmann::json::array();
  for (int k = 0; k < kJammerTermCount; ++k) j["jammer_terms"].push_back(jammer_term_name(k));
  j["frames"] = nlohmann::json::array();
  for (size_t k = 0; k < t.frames.size(); ++k) j["frames"].push_back(frame_json(t, k));
  const EpisodeMetrics& m = t.metrics;
  j["outcome"] = {{"success", m.success},
                  {"collision", m.collision},
                  {"obstacle", m.obstacle},
                  {"timed_out", m.timed_out},
                  {"data_rate", m.data_rate()},
                  {"mission_score", m.mission_score()},
                  {"bits_collected", m.bits_collected},
                  {"bits_available", m.bits_available},
                  {"path_length_m", m.path_length_m},
                  {"steps", m.steps},
                  {"return_collector", m.return_collector},
                  {"return_jammer", m.return_jammer}};
  return j.dump();
}

namespace {

// Buildings (grey) and no-fly zones (pink) as gnuplot objects behind the paths.
std::string obstacle_objects(const Trajectory& t) {
  std::ostringstream out;
  int id = 10;  // 1 and 2 are the departure and landing squares
  for (const Polygon& p : t.polygons) {
    out << "set object " << id++ << " polygon from ";
    for (const Vec2& v : p.vertices) out << v.x() << "," << v.y() << " to ";
    out << p.vertices[0].x() << "," << p.vertices[0].y()
        << " fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind\n";
  }
  for (const Circle& z : t.circles)
    out << "set object " << id++ << " circle at " << z.center.x() << "," << z.center.y() << " size "
        << z.radius_m << " fc rgb '#fcbba1' fs solid 0.7 noborder behind\n";
  return out.str();
}

}  // namespace

std::string plot_trajectory(const Trajectory& t, const std::string& prefix,
                            const std::string& title) {
  const ScenarioConfig& c = t.config;
  std::ostringstream dev, col, jam, tra, ends;
  for (const Device& d : t.devices)
    dev << d.position.x() << " " << d.position.y() << " " << d.group << "\n";
  for (size_t i = 0; i < t.collectors.size(); ++i) {
    for (const Vec2& p : t.collectors[i]) col << p.x() << " " << p.y() << " " << i << "\n";
    col << "\n\n";
  }
  // Where each collector and the jammer started (index 0) and ended (index 1).
  for (int end = 0; end < 2; ++end) {
    for (const auto& path : t.collectors)
      if (!path.empty()) {
        const Vec2& p = end ? path.back() : path.front();
        ends << p.x() << " " << p.y() << "\n";
      }
    if (!t.jammer.empty()) {
      const Vec2& p = end ? t.jammer.back() : t.jammer.front();
      ends << p.x() << " " << p.y() << "\n";
    }
    ends << "\n\n";
  }
  for (const Vec2& p : t.jammer) jam << p.x() << " " << p.y() << "\n";
  for (const auto& path : t.traffic) {
    for (size_t k = 0; k < path.size(); ++k) {
      // Break the line where a T2 UAV jumps to a new route start (it teleports).
      if (k > 0 && (path[k] - path[k - 1]).norm() > 3 * c.traffic_max_speed_mps * c.step_s)
        tra << "\n";
      tra << path[k].x() << " " << path[k].y() << "\n";
    }
    tra << "\n";
  }
  write_file_atomic(prefix + "_devices.dat", dev.str());
  write_file_atomic(prefix + "_collectors.dat", col.str());
  write_file_atomic(prefix + "_jammer.dat", jam.str());
  write_file_atomic(prefix + "_traffic.dat", tra.str());
  write_file_atomic(prefix + "_ends.dat", ends.str());
  const double L = c.size_m, dep = c.departure_size_m, land = c.landing_size_m;
  char dr_text[16];
  std::snprintf(dr_text, sizeof dr_text, "%.3f", t.metrics.data_rate());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 760,760 font 'sans,10'\n"
     << "if (!exists('outfile')) outfile = '" << prefix << ".png'\n"
     << "set output outfile\n"
     << "set title \"" << title << "\\n"
     << (t.metrics.success ? "success" : "failure") << ", DR " << dr_text << ", path "
     << static_cast<int>(t.metrics.path_length_m)
     << " m\" noenhanced\n"  // file names have underscores, not subscripts
     << "set xrange [0:" << L << "]\nset yrange [0:" << L << "]\nset size square\n"
     << "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset key outside bottom center horizontal\n"
     << "set object 1 rect from 0,0 to " << dep << "," << dep
     << " fc rgb '#9ecae1' fs solid 0.6 noborder behind\n"
     << "set object 2 rect from " << L - land << "," << L - land << " to " << L << "," << L
     << " fc rgb '#a1d99b' fs solid 0.6 noborder behind\n"
     << obstacle_objects(t)
     << "set palette defined (0 '#08306b', 1 '#e6550d', 2 '#31a354', 3 '#756bb1', 4 '#636363')\n"
     << "set cbrange [0:4]\nunset colorbox\n"
     << "plot keyentry with boxes fc rgb '#9ecae1' fs solid 0.6 noborder title 'departure area', "
        "\\\n"
     << "     keyentry with boxes fc rgb '#a1d99b' fs solid 0.6 noborder title 'landing area', "
        "\\\n"
     << "     '" << prefix
     << "_traffic.dat' with linespoints dt 2 lc rgb '#444444' pt 7 ps 0.2 title 'T2 UAVs', \\\n"
     << "     '" << prefix
     << "_collectors.dat' using 1:2:3 with linespoints lw 2 pt 7 ps 0.3 lc palette title "
        "'collectors', \\\n";
  if (!t.jammer.empty())
    gp << "     '" << prefix
       << "_jammer.dat' with linespoints lw 2 pt 7 ps 0.3 lc rgb '#de2d26' title 'jammer', \\\n";
  gp << "     '" << prefix
     << "_devices.dat' using 1:2:3 with points pt 9 ps 1.4 lc palette title 'IoT devices', \\\n"
     << "     '" << prefix
     << "_ends.dat' index 0 with points pt 5 ps 1.6 lc rgb 'black' title 'start', \\\n"
     << "     '" << prefix
     << "_ends.dat' index 1 with points pt 3 ps 2.2 lw 2 lc rgb 'black' title 'end'\n";
  write_file_atomic(prefix + ".gp", gp.str());
  // gnuplot draws into a temporary file, copied over PREFIX.png atomically: a kill or a full
  // disk never leaves a half-drawn PNG under the final name.
  const std::string tmp = prefix + ".png.tmp." + std::to_string(::getpid());
  std::string cmd = "gnuplot -e \"outfile='" + tmp + "'\" '" + prefix + ".gp' 2>&1";
  const int status = std::system(cmd.c_str());
  if (status != 0 || !std::filesystem::exists(tmp)) {
    std::filesystem::remove(tmp);
    throw FileError(prefix + ".gp: gnuplot failed");
  }
  std::string png = read_file(tmp);
  std::filesystem::remove(tmp);
  write_file_atomic(prefix + ".png", png);
  return prefix + ".png";
}

}  // namespace uavarena
