#include "analysis/evaluate.h"

#include <algorithm>

namespace uavarena {

std::vector<FinishedEpisode> evaluate(const ScenarioConfig& config, const Side& collector,
                                      const Side& jammer, const EvalOptions& options) {
  int worlds =
      static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(options.worlds, options.episodes)));
  VecWorld env(config, worlds, options.threads, collector_spec(config), jammer_spec(config));
  Rollout rollout(env, collector, jammer);
  rollout.reset(options.seed, options.episodes);
  std::vector<FinishedEpisode> out;
  out.reserve(options.episodes);
  while (!env.all_idle()) {
    rollout.step();
    if (env.finished().empty()) continue;
    out.insert(out.end(), env.finished().begin(), env.finished().end());
    if (options.progress) options.progress(static_cast<int64_t>(out.size()), options.episodes);
  }
  std::sort(out.begin(), out.end(), [](const FinishedEpisode& a, const FinishedEpisode& b) {
    return a.episode < b.episode;
  });
  return out;
}

std::vector<EpisodeMetrics> metrics_of(const std::vector<FinishedEpisode>& episodes) {
  std::vector<EpisodeMetrics> out;
  out.reserve(episodes.size());
  for (const FinishedEpisode& e : episodes) out.push_back(e.metrics);
  return out;
}

}  // namespace uavarena
