// What both reports (report.cpp: a league's; report_run.cpp: a training run's) are made of:
// the .dat number format, reading the runs' CSV and JSON logs, running gnuplot, and ReportWriter,
// which writes a report's files atomically and renders its figures. Internal to analysis/report*.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/report.h"
#include "analysis/trajectory.h"
#include "core/atomic_file.h"
#include "core/text.h"

namespace uavarena::report_detail {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Numbers in .dat files: short, and gnuplot reads them.
std::string num(double v);

std::string shell_quote(const std::string& s);

// Runs a shell command; returns its exit status (127: not found) and its output.
int run_command(const std::string& command, std::string& output);

std::string last_lines(const std::string& text, int count);

// A gnuplot string literal in single quotes.
std::string gp_string(const std::string& s);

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

std::vector<std::string> split(const std::string& line, char sep);

// Reads a log written line by line (train.csv, eval.csv): a header, then numeric rows. A final
// line without its newline (a run killed mid-write) is dropped; anything else malformed is a
// FileError naming the file and line.
NumericCsv read_numeric_csv(const std::string& path, const std::vector<std::string>& required);

json read_json_file(const std::string& path);

// Trailing moving average of y over `window` entries, thinned to at most max_points points
// (the last point is always kept). Returns (index, average) pairs, from the first full window
// on (an average of the first few episodes alone spikes); with fewer entries than the window,
// the one average of them all.
std::vector<std::pair<size_t, double>> moving_average(const std::vector<double>& y, int window,
                                                      int max_points);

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

}  // namespace uavarena::report_detail
