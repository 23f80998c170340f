// Evaluation of a pairing: E episodes (numbered 0..E-1, seeds derived from one evaluation
// seed, so every pairing evaluated with the same seed meets the same episodes: common random
// numbers) of a collector side against a jammer side, through players' rollouts. The one
// evaluation path: eval, h2h, the league's payoff cells, exploit, robustness, tune and impact
// all play their episodes through it (here, below league/, so that the league may use it).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "arena/vec_world.h"
#include "players/rollout.h"

namespace uavarena {

struct EvalOptions {
  int64_t episodes = 100;
  uint64_t seed = 1;
  int worlds = 16;
  int threads = 1;
  // Only the episodes [first_episode, end_episode) of 0..episodes-1 run (end_episode < 0:
  // up to episodes), with the same seeds as in the whole evaluation: a slice of it.
  int64_t first_episode = 0;
  int64_t end_episode = -1;
  // Called after each step that finished episodes, with the running count.
  std::function<void(int64_t done, int64_t total)> progress;
  // Polled after every step: true ends the evaluation there, with the episodes finished so
  // far (eval's answer to SIGINT; complete_prefix gives the part that is a fair sample).
  std::function<bool()> stop;
  // The name of the test exit point just before evaluate_shared's ranks meet
  // (parallel::test_exit_point; the league's cells use "league-cell").
  const char* exit_point = "eval";
};

// The longest run of episodes first, first + 1, ... that `episodes` (in episode order) holds:
// a stopped evaluation's fair part. The other finished episodes are not a fair sample, since
// short episodes (a collision, an early landing) end first.
std::vector<FinishedEpisode> complete_prefix(std::vector<FinishedEpisode> episodes, int64_t first);

// Runs the episodes (of the slice) and returns them in episode order. The layouts the
// environment writes are the config's; members that name their own layout get it (see Rollout).
std::vector<FinishedEpisode> evaluate(const ScenarioConfig& config, const Side& collector,
                                      const Side& jammer, const EvalOptions& options);

// The slice [first, end) of E episodes that rank `rank` of `ranks` runs: E r / P .. E (r+1) / P.
std::pair<int64_t, int64_t> episode_slice(int64_t episodes, int rank, int ranks);

// One evaluation shared by every rank of parallel::world() (each rank calls it with the same
// arguments): rank r runs its episode_slice, the root gathers every episode. Returns all E
// episodes in episode order on the root (exactly what evaluate() returns) and nothing on the
// other ranks. Progress is reported on the root only (its own slice, scaled to E). With one
// process it is evaluate().
std::vector<FinishedEpisode> evaluate_shared(const ScenarioConfig& config, const Side& collector,
                                             const Side& jammer, const EvalOptions& options);

// A batch of evaluations of `episodes` episodes each (the cells of h2h or impact), shared by
// every rank of parallel::world(): rank r plays its episode_slice of every cell, and the
// ranks meet once at the end rather than after every cell (each meeting waits for the
// slower rank). Slicing every cell, not one list of cells x episodes, keeps the ranks'
// loads equal when cells cost different amounts (a scripted collector's cell against a
// network's). play(cell, first, end) returns the episodes [first, end) of that cell in
// episode order (evaluate() of the slice); it is called in cell order. Returns every cell's
// episodes, in episode order, on the root and nothing on the other ranks. With one process
// it plays every cell whole.
using CellPlayer =
    std::function<std::vector<FinishedEpisode>(int64_t cell, int64_t first, int64_t end)>;
std::vector<std::vector<FinishedEpisode>> evaluate_cells_shared(int64_t cells, int64_t episodes,
                                                                const CellPlayer& play);

std::vector<EpisodeMetrics> metrics_of(const std::vector<FinishedEpisode>& episodes);

// An episode's value in a payoff cell: 1 or 0 for success with metric "sr", else the mission
// score (success x DR). The one rule of h2h's cells and the league's (league.payoff).
inline double cell_value(const EpisodeMetrics& m, const std::string& metric) {
  return metric == "sr" ? (m.success ? 1.0 : 0.0) : m.mission_score();
}

// The per-episode CSV of `eval --episodes-csv` and of exploit's episodes.csv, one column set:
// success, collision, obstacle, timed_out, bits_collected, bits_available, score (the mission
// score), path_length_m, steps, mean_sinr_db, each name after `prefix` (exploit sets several
// players' outcomes side by side). Numbers in round-trip form (core/text.h).
std::string episode_csv_columns(const std::string& prefix = "");
// One episode's values in those columns, comma-separated.
std::string episode_csv_values(const EpisodeMetrics& m);

}  // namespace uavarena
