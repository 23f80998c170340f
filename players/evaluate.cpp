#include "players/evaluate.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/text.h"
#include "parallel/comm.h"

namespace uavarena {

std::vector<FinishedEpisode> evaluate(const ScenarioConfig& config, const Side& collector,
                                      const Side& jammer, const EvalOptions& options) {
  const int64_t first = std::max<int64_t>(0, options.first_episode);
  const int64_t end =
      options.end_episode < 0 ? options.episodes : std::min(options.end_episode, options.episodes);
  std::vector<FinishedEpisode> out;
  if (end <= first) return out;
  const int64_t count = end - first;
  int worlds = static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(options.worlds, count)));
  VecWorld env(config, worlds, options.threads, collector_spec(config), jammer_spec(config));
  Rollout rollout(env, collector, jammer);
  rollout.reset(options.seed, end, first);
  out.reserve(count);
  while (!env.all_idle()) {
    rollout.step();
    if (env.finished().empty()) continue;
    out.insert(out.end(), env.finished().begin(), env.finished().end());
    if (options.progress) options.progress(static_cast<int64_t>(out.size()), count);
    if (options.stop && options.stop()) break;
  }
  std::sort(out.begin(), out.end(), [](const FinishedEpisode& a, const FinishedEpisode& b) {
    return a.episode < b.episode;
  });
  return out;
}

std::vector<FinishedEpisode> complete_prefix(std::vector<FinishedEpisode> episodes, int64_t first) {
  size_t k = 0;
  while (k < episodes.size() && episodes[k].episode == first + static_cast<int64_t>(k)) ++k;
  episodes.resize(k);
  return episodes;
}

std::pair<int64_t, int64_t> episode_slice(int64_t episodes, int rank, int ranks) {
  auto at = [&](int r) { return episodes / ranks * r + episodes % ranks * r / ranks; };
  return {at(rank), at(rank + 1)};
}

std::vector<FinishedEpisode> evaluate_shared(const ScenarioConfig& config, const Side& collector,
                                             const Side& jammer, const EvalOptions& options) {
  const parallel::Comm& comm = parallel::world();
  if (comm.size() == 1) return evaluate(config, collector, jammer, options);
  EvalOptions mine = options;
  auto [first, end] = episode_slice(options.episodes, comm.rank(), comm.size());
  mine.first_episode = first;
  mine.end_episode = end;
  mine.progress = nullptr;
  if (comm.is_root() && options.progress && end > first) {
    const int64_t total = options.episodes, share = end - first;
    mine.progress = [&options, total, share](int64_t done, int64_t) {
      options.progress(done == share ? total : done * total / share, total);
    };
  }
  std::vector<FinishedEpisode> local = evaluate(config, collector, jammer, mine);
  parallel::test_exit_point(options.exit_point);
  std::vector<FinishedEpisode> all = comm.gather_records(local);
  std::sort(all.begin(), all.end(), [](const FinishedEpisode& a, const FinishedEpisode& b) {
    return a.episode < b.episode;
  });
  return all;
}

std::vector<std::vector<FinishedEpisode>> evaluate_cells_shared(int64_t cells, int64_t episodes,
                                                                const CellPlayer& play) {
  const parallel::Comm& comm = parallel::world();
  std::vector<FinishedEpisode> mine;
  auto [first, end] = episode_slice(episodes, comm.rank(), comm.size());
  for (int64_t cell = 0; cell < cells && first < end; ++cell) {
    std::vector<FinishedEpisode> part = play(cell, first, end);
    mine.insert(mine.end(), part.begin(), part.end());
  }
  std::vector<FinishedEpisode> all = mine;
  if (comm.size() > 1) {
    parallel::test_exit_point("eval");
    all = comm.gather_records(mine);
  }
  if (!comm.is_root()) return {};
  if (static_cast<int64_t>(all.size()) != cells * episodes)
    throw std::logic_error("evaluate_cells_shared: " + std::to_string(all.size()) +
                           " episodes gathered, expected " + std::to_string(cells * episodes));
  // `all` is rank-major: rank r's slice of cell 0, of cell 1, ..., then rank r + 1's.
  std::vector<std::vector<FinishedEpisode>> out(static_cast<size_t>(cells));
  auto at = all.begin();
  for (int r = 0; r < comm.size(); ++r) {
    auto [lo, hi] = episode_slice(episodes, r, comm.size());
    for (int64_t cell = 0; cell < cells; ++cell, at += hi - lo)
      out[cell].insert(out[cell].end(), at, at + (hi - lo));
  }
  return out;
}

std::vector<EpisodeMetrics> metrics_of(const std::vector<FinishedEpisode>& episodes) {
  std::vector<EpisodeMetrics> out;
  out.reserve(episodes.size());
  for (const FinishedEpisode& e : episodes) out.push_back(e.metrics);
  return out;
}

std::string episode_csv_columns(const std::string& prefix) {
  std::string out;
  for (const char* column : {"success", "collision", "obstacle", "timed_out", "bits_collected",
                             "bits_available", "score", "path_length_m", "steps", "mean_sinr_db"})
    out += (out.empty() ? "" : ",") + prefix + column;
  return out;
}

std::string episode_csv_values(const EpisodeMetrics& m) {
  const double mean_sinr_db = m.associated_steps ? m.sinr_db_sum / m.associated_steps : 0.0;
  std::string out;
  for (int flag : {m.success, m.collision, m.obstacle, m.timed_out})
    out += std::to_string(flag) + ",";
  for (double v : {m.bits_collected, m.bits_available, m.mission_score(), m.path_length_m})
    out += round_trip_text(v) + ",";
  return out + std::to_string(m.steps) + "," + round_trip_text(mean_sinr_db);
}

}  // namespace uavarena
