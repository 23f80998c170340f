#include "players/rollout.h"

#include <algorithm>
#include <numeric>

#include "arena/rng.h"
#include "core/seed_streams.h"

namespace uavarena {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void normalise(Side& side) {
  double total = std::accumulate(side.weights.begin(), side.weights.end(), 0.0);
  if (side.weights.size() != side.members.size() || total <= 0) {
    side.weights.assign(side.members.size(),
                        side.members.empty() ? 0.0 : 1.0 / side.members.size());
    return;
  }
  for (double& w : side.weights) w /= total;
}

int draw(const Side& side, uint64_t seed) {
  return side.members.size() <= 1 ? 0 : draw_member(side.weights, seed);
}

constexpr uint64_t kCollectorDrawStream = seed_stream::kCollectorDraw,
                   kJammerDrawStream = seed_stream::kJammerDraw;

}  // namespace

int draw_member(const std::vector<double>& weights, uint64_t seed) {
  Rng rng(seed);
  double u = rng.uniform(), cum = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    cum += weights[i];
    if (u < cum) return static_cast<int>(i);
  }
  return static_cast<int>(weights.size()) - 1;
}

Rollout::Rollout(VecWorld& env, Side collector, Side jammer)
    : env_(env), collector_(std::move(collector)), jammer_(std::move(jammer)) {
  normalise(collector_);
  normalise(jammer_);
  const int M = env_.num_worlds(), K = env_.collectors_per_world();
  for (Policy* p : collector_.members)
    collector_layouts_.emplace_back(Role::kCollector,
                                    p->observation_spec().value_or(env_.collector_layout().spec()));
  std::vector<uint8_t> absent;  // per jammer member: "none", no jammer in its episodes
  for (Policy* p : jammer_.members) {
    jammer_layouts_.emplace_back(Role::kJammer,
                                 p ? p->observation_spec().value_or(env_.jammer_layout().spec())
                                   : env_.jammer_layout().spec());
    absent.push_back(p == nullptr);
  }
  // The worlds leave the jammer out of exactly the episodes that draw_members() gives "none".
  VecWorld::JammerAbsence absence;
  if (std::find(absent.begin(), absent.end(), 1) != absent.end())
    absence = [side = jammer_, absent](uint64_t episode_seed) {
      return absent[draw(side, derive_seed(episode_seed, kJammerDrawStream))] != 0;
    };
  env_.set_jammer_absence(std::move(absence));
  collector_member_.assign(M, 0);
  jammer_member_.assign(M, 0);
  drawn_for_episode_.assign(M, -2);
  collector_actions_.assign(static_cast<size_t>(M) * K, 0);
  jammer_actions_.assign(M, 0);
  gather_.reserve(static_cast<size_t>(M) * K *
                  std::max(env_.collector_layout().size(), env_.jammer_layout().size()));
  gather_actions_.reserve(static_cast<size_t>(M) * K);
  gather_rows_.reserve(static_cast<size_t>(M) * K);
  world_rows_.reserve(static_cast<size_t>(M) * K);
}

void Rollout::reset(uint64_t base_seed, int64_t episode_limit, int64_t first_episode) {
  auto t = Clock::now();
  env_.reset(base_seed, episode_limit, first_episode);
  times_.arena_s += seconds_since(t);
  std::fill(drawn_for_episode_.begin(), drawn_for_episode_.end(), -2);
  draw_members();
}

void Rollout::draw_members() {
  for (int w = 0; w < env_.num_worlds(); ++w) {
    int64_t e = env_.episode_of(w);
    if (e == drawn_for_episode_[w]) continue;
    drawn_for_episode_[w] = e;
    if (e < 0) continue;
    collector_member_[w] = draw(collector_, derive_seed(env_.seed_of(w), kCollectorDrawStream));
    jammer_member_[w] = draw(jammer_, derive_seed(env_.seed_of(w), kJammerDrawStream));
  }
}

void Rollout::act_side(const Side& side, Role role, const std::vector<ObservationLayout>& layouts,
                       const std::vector<int>& member, const float* obs, int obs_dim,
                       int rows_per_world, const std::vector<uint8_t>& live,
                       std::vector<int32_t>& out) {
  std::fill(out.begin(), out.end(), 0);
  for (size_t m = 0; m < side.members.size(); ++m) {
    if (side.members[m] == nullptr) continue;  // "none": its worlds have no jammer to act
    gather_rows_.clear();
    for (int w = 0; w < env_.num_worlds(); ++w) {
      if (member[w] != static_cast<int>(m)) continue;
      for (int k = 0; k < rows_per_world; ++k) {
        int row = w * rows_per_world + k;
        if (live[row]) gather_rows_.push_back(row);
      }
    }
    if (gather_rows_.empty()) continue;
    const int n = static_cast<int>(gather_rows_.size());
    const float* batch = obs;
    int dim = obs_dim;
    const ObservationLayout& layout = layouts[m];
    const ObservationLayout& env_layout =
        role == Role::kCollector ? env_.collector_layout() : env_.jammer_layout();
    bool contiguous = gather_rows_.back() - gather_rows_.front() + 1 == n;
    if (!(layout.spec() == env_layout.spec())) {
      // This member reads another layout: build it from the worlds directly.
      gather_.resize(static_cast<size_t>(n) * layout.size());
      for (int r = 0; r < n; ++r) {
        const World& world = env_.world(gather_rows_[r] / rows_per_world);
        float* dst = gather_.data() + static_cast<size_t>(r) * layout.size();
        if (role == Role::kCollector)
          world.write_collector_observation(gather_rows_[r] % rows_per_world, layout, dst);
        else
          world.write_jammer_observation(layout, dst);
      }
      batch = gather_.data();
      dim = layout.size();
    } else if (contiguous) {
      batch = obs + static_cast<size_t>(gather_rows_.front()) * obs_dim;
    } else {
      gather_.resize(static_cast<size_t>(n) * obs_dim);
      for (int r = 0; r < n; ++r)
        std::copy_n(obs + static_cast<size_t>(gather_rows_[r]) * obs_dim, obs_dim,
                    gather_.data() + static_cast<size_t>(r) * obs_dim);
      batch = gather_.data();
    }
    gather_actions_.resize(n);
    Policy& policy = *side.members[m];
    if (policy.plans_in_worlds()) {
      world_rows_.resize(n);
      for (int r = 0; r < n; ++r) {
        const int w = gather_rows_[r] / rows_per_world;
        world_rows_[r] = {&env_.world(w),
                          role == Role::kCollector ? gather_rows_[r] % rows_per_world : -1,
                          env_.seed_of(w)};
      }
      policy.act_in_worlds(batch, n, dim, world_rows_.data(), gather_actions_.data());
    } else {
      policy.act(batch, n, dim, gather_actions_.data());
    }
    for (int r = 0; r < n; ++r) out[gather_rows_[r]] = gather_actions_[r];
  }
}

void Rollout::step() {
  auto t = Clock::now();
  const int Dc = env_.collector_layout().size(), Dj = env_.jammer_layout().size();
  if (keep_transitions_) {
    last_collector_obs_.assign(env_.collector_rows().obs.data(),
                               env_.collector_rows().obs.data() + collector_actions_.size() * Dc);
    if (env_.has_jammer())
      last_jammer_obs_.assign(env_.jammer_rows().obs.data(),
                              env_.jammer_rows().obs.data() + jammer_actions_.size() * Dj);
  }
  act_side(collector_, Role::kCollector, collector_layouts_, collector_member_,
           env_.collector_rows().obs.data(), Dc, env_.collectors_per_world(),
           env_.collector_rows().live, collector_actions_);
  if (env_.has_jammer())
    act_side(jammer_, Role::kJammer, jammer_layouts_, jammer_member_, env_.jammer_rows().obs.data(),
             Dj, 1, env_.jammer_rows().live, jammer_actions_);
  auto t2 = Clock::now();
  times_.acting_s += std::chrono::duration<double>(t2 - t).count();
  env_.step(collector_actions_.data(), jammer_actions_.data());
  times_.arena_s += seconds_since(t2);
  draw_members();
}

std::vector<FinishedEpisode> Rollout::run_to_end() {
  std::vector<FinishedEpisode> out;
  while (!env_.all_idle()) {
    step();
    out.insert(out.end(), env_.finished().begin(), env_.finished().end());
  }
  std::sort(out.begin(), out.end(), [](const FinishedEpisode& a, const FinishedEpisode& b) {
    return a.episode < b.episode;
  });
  return out;
}

}  // namespace uavarena
