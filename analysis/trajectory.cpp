#include "analysis/trajectory.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"

namespace uavarena {

Trajectory record_trajectory(const ScenarioConfig& config, const Side& collector,
                             const Side& jammer, uint64_t seed, int64_t episode) {
  Trajectory t;
  t.config = config;
  // One world playing exactly `episode`: a VecWorld of episode+1 worlds would, but a single
  // world with the episode's seed is the same episode (seeds depend only on the number).
  VecWorld env(config, 1, 1, collector_spec(config), jammer_spec(config));
  Rollout rollout(env, collector, jammer);
  rollout.reset(seed, -1);
  // Skip to the requested episode number: world 0 of 1 plays 0, 1, 2, ...
  while (env.episode_of(0) < episode) rollout.step();
  const World& w = env.world(0);
  t.devices = w.devices();
  t.polygons = w.polygons();
  t.circles = w.circles();
  t.collectors.assign(w.collector_count(), {});
  t.traffic.assign(w.traffic().count(), {});
  auto record = [&] {
    for (int i = 0; i < w.collector_count(); ++i)
      t.collectors[i].push_back(w.collectors()[i].position);
    if (w.has_jammer()) t.jammer.push_back(w.jammer().position);
    for (int i = 0; i < w.traffic().count(); ++i) t.traffic[i].push_back(w.traffic().position(i));
  };
  record();
  for (;;) {
    rollout.step();
    if (!env.finished().empty()) {
      t.metrics = env.finished().front().metrics;
      break;
    }
    record();
  }
  return t;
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
