#include <filesystem>
#include <iostream>

#include "analysis/replay.h"
#include "cli/commands.h"
#include "cli/episode_choice.h"
#include "cli/options.h"
#include "core/atomic_file.h"

namespace uavarena::cli {

namespace {

const char* kReplayUsage =
    "--collector POLICY [--jammer POLICY|none] [--seed S] [--episode N] [keys] --out FILE.html\n\n"
    "Writes one self-contained HTML page (script, style and data inline; it opens offline) that\n"
    "replays the episode eval plays first with the same seed, players and keys (--episode N:\n"
    "the Nth): the map, devices filled by the data they hold, the UAVs with short trails, the\n"
    "jammer's range, each collector's link coloured by SINR against the threshold, and a panel\n"
    "with time, data collected, DR so far, the step's reward terms and the outcome. Open it in a\n"
    "browser; FILE.html#t=SECONDS or FILE.html#end opens it at that moment.";

}  // namespace

int cmd_replay(int argc, char** argv) {
  po::options_description desc("replay options");
  desc.add_options()("out", po::value<std::string>(), "the HTML file to write (required)")(
      "title", po::value<std::string>(), "the page's title (default: players, seed, episode)");
  add_episode_choice_options(desc,
                             "collector policy or mixture (checkpoint or scripted; required)");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "replay", kReplayUsage, desc, vm)) return 0;
  if (!vm.count("out")) throw UsageError("missing --out FILE.html");
  const std::string out = vm["out"].as<std::string>();
  if (out.empty()) throw UsageError("--out is empty; give a file name (DIR/replay.html)");
  if (std::filesystem::is_directory(out))
    throw UsageError("--out '" + out + "' is a directory; give a file name (DIR/replay.html)");
  EpisodeChoice choice = episode_choice_from(vm, "");
  // Every input is valid: create the file's directory (a file in its way is an error).
  const std::string parent = std::filesystem::path(out).parent_path().string();
  if (!parent.empty()) ensure_writable_dir(parent);
  Trajectory t = record_episode(choice);
  write_replay(t, vm.count("title") ? vm["title"].as<std::string>() : replay_title(t), out);
  std::cout << "wrote " << out << " (" << t.metrics.steps << " steps, "
            << (t.metrics.success ? "success" : "failure") << ")\n";
  return 0;
}

}  // namespace uavarena::cli
