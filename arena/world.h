// The simulated world: collectors (controlled), an optional jammer (controlled), T2 traffic
// (ORCA, blind to collectors and jammer), IoT devices, obstacles and no-fly zones.
//
// API in the PettingZoo-parallel style: reset(seed) starts an episode; step(actions) advances
// every entity by one step and sets, per controlled agent, a reward with its per-term
// breakdown and the terminated / truncated flags; observations are written on request into a
// caller's float buffer with the layout the caller names (so a policy trained with another
// layout can be served where it makes sense). One seed fixes the whole episode.
//
// A World is cheap to copy: the immutable part (arena/scenario.h: config, velocity sets,
// obstacle geometry) is shared; the state is a few flat vectors. After reset(), step() and the
// observation writers do not allocate.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "arena/channel.h"
#include "arena/kinematics.h"
#include "arena/observation.h"
#include "arena/scenario.h"
#include "arena/scenario_config.h"
#include "arena/traffic.h"

namespace uavarena {

// Collector reward terms, in breakdown order: (enum value, name in logs, sidecars and Python),
// declared once here; docs/model.md, "Rewards", gives each formula and weight key.
#define UAVARENA_COLLECTOR_TERMS(X)         \
  X(kTermData, "data")                      \
  X(kTermProximity, "proximity")            \
  X(kTermCollision, "collision")            \
  X(kTermObstacle, "obstacle")              \
  X(kTermDeadline, "deadline")              \
  X(kTermMissedDeadline, "missed_deadline") \
  X(kTermArrival, "arrival")                \
  X(kTermStep, "step")                      \
  X(kTermJammerDistance, "jammer_distance") \
  X(kTermPeerDistance, "peer_distance")     \
  X(kTermShaping, "shaping")
// Jammer reward terms, likewise. kJamTermScore: game mode, minus the collectors' mission
// score as it accrues.
#define UAVARENA_JAMMER_TERMS(X)               \
  X(kJamTermSinr, "sinr")                      \
  X(kJamTermDistance, "distance")              \
  X(kJamTermCollision, "collision")            \
  X(kJamTermObstacle, "obstacle")              \
  X(kJamTermMissedDeadline, "missed_deadline") \
  X(kJamTermArrival, "arrival")                \
  X(kJamTermStep, "step")                      \
  X(kJamTermScore, "score")
#define UAVARENA_TERM_ENUM(id, name) id,
enum CollectorTerm : int { UAVARENA_COLLECTOR_TERMS(UAVARENA_TERM_ENUM) kCollectorTermCount };
enum JammerTerm : int { UAVARENA_JAMMER_TERMS(UAVARENA_TERM_ENUM) kJammerTermCount };
#undef UAVARENA_TERM_ENUM
const char* collector_term_name(int term);
const char* jammer_term_name(int term);

enum class UavStatus : uint8_t {
  kFlying,
  kArrived,
  kCollided,
  kHitObstacle,
  kOutOfBounds,
  kTimedOut
};

// The UAV entered an obstacle or no-fly zone, or left the area.
inline bool is_obstacle_status(UavStatus s) {
  return s == UavStatus::kHitObstacle || s == UavStatus::kOutOfBounds;
}

// A controlled UAV (collector or jammer).
struct UavState {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  Vec2 goal = Vec2::Zero();
  double heading = 0;  // direction of flight, radians
  double path_length_m = 0;
  UavStatus status = UavStatus::kFlying;
  bool flying() const { return status == UavStatus::kFlying; }
  // Direction of the agent frame's x-axis (radians): toward the destination (0 there).
  double frame_angle() const {
    const Vec2 d = goal - position;
    return d.squaredNorm() > 1e-18 ? std::atan2(d.y(), d.x()) : 0.0;
  }
};

struct Device {
  Vec2 position = Vec2::Zero();
  double initial_bits = 0;
  double remaining_bits = 0;
  int group = 0;            // the collector that serves it
  bool associated = false;  // served during the last step
  double rx_dbm = -300;     // received power at its collector during the last step
  bool active() const { return remaining_bits > 0; }
};

// Per-episode results (docs/model.md, "Metrics").
struct EpisodeMetrics {
  bool success = false;    // every collector arrived, no collision, before the deadline
  bool collision = false;  // some collector collided with a UAV
  bool obstacle = false;   // some collector entered an obstacle / no-fly zone / left the area
  bool timed_out = false;  // some collector was still flying at the deadline
  double bits_collected = 0;
  double bits_available = 0;
  double path_length_m = 0;  // mean over collectors
  int steps = 0;
  double sinr_db_sum = 0;  // over collector-steps with an association
  int associated_steps = 0;
  bool jammer_collided = false;
  bool jammer_arrived = false;
  double return_collector = 0;  // summed reward of collector 0
  double return_jammer = 0;
  // The share of the devices' data collected (DR before averaging over successful missions);
  // 1 when there was none to collect, since nothing was missed. The one definition.
  double data_rate() const { return bits_available > 0 ? bits_collected / bits_available : 1.0; }
  // Mission score used as the league payoff: success x DR.
  double mission_score() const { return success ? data_rate() : 0.0; }
};

struct AgentStep {
  double reward = 0;
  bool terminated = false;  // arrival, collision, obstacle, or deadline (time is observed)
  bool truncated = false;   // cut for a reason outside the agent's MDP (episode ended early)
  bool acted = false;       // the agent was flying at the start of the step
};

class World {
 public:
  // Plays `scenario` (shared with every other World that plays it).
  explicit World(std::shared_ptr<const Scenario> scenario);
  // Compiles `config` (which must have passed validate()) for this World alone.
  explicit World(const ScenarioConfig& config);

  // Starts an episode. Same seed, same episode. In the jammer scenario, jammer_present =
  // false leaves the jammer out of this episode (a mixture's "none" member): the episode is
  // then the single scenario's with the same seed.
  void reset(uint64_t seed, bool jammer_present = true);

  // Advances one step. collector_actions has collector_count() entries (ignored for agents
  // that are done); jammer_action is ignored without a jammer.
  void step(const int32_t* collector_actions, int32_t jammer_action);

  // Draws the rest of the episode's randomness (the traffic's new routes, the fading) from
  // `seed` instead of the episode's own streams. The state is unchanged, so copies of one
  // world reseeded alike play the same future, and reseeded differently, other futures: a
  // planner's sampled futures (players/rollout_planner.h), which must not know the real one.
  void reseed_future(uint64_t seed);

  bool episode_over() const { return episode_over_; }
  const EpisodeMetrics& metrics() const { return metrics_; }

  // Observations in the named layout (see ObservationLayout). `out` has layout.size() floats.
  void write_collector_observation(int collector, const ObservationLayout& layout,
                                   float* out) const;
  void write_jammer_observation(const ObservationLayout& layout, float* out) const;

  const AgentStep& collector_step(int i) const { return collector_steps_[i]; }
  const AgentStep& jammer_step() const { return jammer_step_; }
  const std::array<double, kCollectorTermCount>& collector_terms(int i) const {
    return collector_terms_[i];
  }
  const std::array<double, kJammerTermCount>& jammer_terms() const { return jammer_terms_; }

  const Scenario& scenario() const { return *scenario_; }
  const ScenarioConfig& config() const { return scenario_->config; }
  const VelocitySet& collector_actions() const { return scenario_->collector_velocities; }
  const VelocitySet& jammer_actions() const { return scenario_->jammer_velocities; }
  int collector_count() const { return static_cast<int>(collectors_.size()); }
  // This episode has a jammer: the scenario's, unless reset() left it out.
  bool has_jammer() const { return scenario_->config.has_jammer() && jammer_present_; }
  const std::vector<UavState>& collectors() const { return collectors_; }
  const UavState& jammer() const { return jammer_; }
  bool jammer_active() const { return has_jammer() && jammer_.flying(); }
  const std::vector<Device>& devices() const { return devices_; }
  const Traffic& traffic() const { return traffic_; }
  // This episode's buildings: the config's fixed polygons, then its random buildings.
  const std::vector<Polygon>& polygons() const { return polygons_; }
  const std::vector<Circle>& circles() const { return scenario_->circles; }
  double time_s() const { return time_s_; }
  int step_count() const { return step_count_; }
  // SINR (dB) at collector i for its association during the last step, or -inf.
  double collector_sinr_db(int i) const { return collector_sinr_db_[i]; }
  // The device collector i tried to serve during the last step (-1: none), the link's SINR
  // (dB), also when it fell below the threshold and no data flowed, and its SNR (dB: the SINR
  // without the jammer), which tells a jammed link from one too weak anyway.
  int collector_link_device(int i) const { return link_device_[i]; }
  double collector_link_sinr_db(int i) const { return link_sinr_db_[i]; }
  double collector_link_snr_db(int i) const { return collector_snr_no_jam_db_[i]; }

  // Test hook: applies a rigid motion (rotation about the origin, then translation) to every
  // position, velocity, goal and heading. Obstacles and the area boundary are not moved, so
  // use it in obstacle-free worlds and do not step afterwards.
  void transform_for_test(double angle, const Vec2& translation);

  // Test hooks: place entities exactly. A collector (or the jammer, if the scenario has one)
  // is put at `position` with `velocity` and `goal` and keeps flying; its heading follows the
  // velocity, or the goal direction at rest. A T2 UAV is put at `position`, flying toward
  // `goal` at `speed` (its preferred and maximum speed). A device is moved to `position`, or
  // given `bits` of data left (0 = finished). Received powers are updated, so observations
  // are consistent right away.
  void set_collector_for_test(int i, const Vec2& position, const Vec2& velocity, const Vec2& goal);
  void set_jammer_for_test(const Vec2& position, const Vec2& velocity, const Vec2& goal);
  void set_traffic_for_test(int t, const Vec2& position, const Vec2& goal, double speed);
  void set_device_position_for_test(int k, const Vec2& position);
  void set_device_remaining_for_test(int k, double bits);

 private:
  // A point uniform in the square [lo, lo + size]^2 (x drawn first).
  static Vec2 uniform_in_square(Rng& rng, double lo, double size);
  void place_layout(Rng& rng);
  void place_buildings(Rng& rng);
  void move_uav(UavState& uav, const VelocitySet& set, int32_t action, Vec2& previous);
  bool hits_obstacle(const Vec2& from, const Vec2& to, double radius) const;
  bool out_of_bounds(const Vec2& p) const;
  void update_device_rx();
  void collect_data();
  void compute_collector_rewards();
  void compute_jammer_reward();
  double nearest_uav_gap(int collector) const;
  void write_self(const UavState& u, const KinematicsConfig& k, double frame_angle, float* p) const;
  void write_obstacles(const Vec2& position, double ca, double sa, double range, int slots,
                       bool boundary, float* p) const;
  void write_buildings(const Vec2& position, double ca, double sa, int slots, float* p) const;
  void record_history();
  // The "legal_actions" block (ObservationSpec::action_mask) of collector i, or of the jammer
  // for i = -1.
  void write_legal_actions(int i, const ObservationSpec& spec, float* p) const;
  // Bits collected so far from the devices of group i (all groups for i = -1).
  double bits_collected(int group) const;

  std::shared_ptr<const Scenario> scenario_;
  Traffic traffic_;
  std::vector<UavState> collectors_;
  std::vector<Vec2> collector_previous_;
  UavState jammer_;
  Vec2 jammer_previous_ = Vec2::Zero();
  std::vector<Device> devices_;
  std::vector<double> group_bits_available_;
  std::vector<double> step_bits_;  // per collector, this step
  std::vector<double> collector_sinr_db_;
  std::vector<double> collector_snr_no_jam_db_;
  std::vector<int> link_device_;      // per collector: see collector_link_device
  std::vector<double> link_sinr_db_;  // per collector: see collector_link_sinr_db
  std::vector<AgentStep> collector_steps_;
  std::vector<std::array<double, kCollectorTermCount>> collector_terms_;
  AgentStep jammer_step_;
  std::array<double, kJammerTermCount> jammer_terms_{};
  std::vector<uint8_t> was_flying_;
  std::vector<double> potential_before_;  // shaping potential Phi at the start of the step
  // Phi of collector i now: -(distance to its nearest active device, else its goal) / size.
  double shaping_potential(int i) const;
  // Ring buffers of the last kMaxHistory steps: jammer positions (for collectors) and
  // collector observable vectors (for the jammer).
  static constexpr int kMaxHistory = 64;
  std::vector<Vec2> jammer_history_;
  std::vector<uint8_t> jammer_history_valid_;
  struct CollectorTrace {
    Vec2 position, velocity;
    bool associated;
    bool valid;
  };
  std::vector<CollectorTrace> collector_history_;
  int history_head_ = 0;
  // The jammer's record of collector 0 (its "collector_record" block): where it was last
  // sensed and when, and the device it serves or served last (-1: none yet).
  struct CollectorRecord {
    bool seen = false;
    Vec2 position = Vec2::Zero(), velocity = Vec2::Zero();
    double time_s = 0;
    int served_device = -1;
    bool serving = false;
  };
  CollectorRecord record_;
  // A scratch buffer whose copies keep the capacity (not the contents), so that a copied
  // world does not allocate in step() or the observation writers either.
  template <typename T>
  struct ScratchVector : std::vector<T> {
    ScratchVector() = default;
    ScratchVector(const ScratchVector& o) : std::vector<T>() { this->reserve(o.capacity()); }
    ScratchVector& operator=(const ScratchVector& o) {
      this->clear();
      this->reserve(o.capacity());
      return *this;
    }
    ScratchVector(ScratchVector&&) = default;
    ScratchVector& operator=(ScratchVector&&) = default;
  };
  // Scratch for observation writing (sorting), sized at construction.
  mutable ScratchVector<std::pair<double, int>> scratch_;
  // Sorts scratch_ (squared distance, device index) into the layout's device slot order.
  void sort_device_slots(const ObservationSpec& spec) const;
  // Scratch of reset(): positions T2 traffic must start clear of.
  ScratchVector<Vec2> keep_clear_;
  Rng fading_rng_;
  EpisodeMetrics metrics_;
  double time_s_ = 0;
  int step_count_ = 0;
  bool episode_over_ = true;
  bool jammer_present_ = true;  // this episode's; see reset()
  // The fixed polygons (Scenario) and this episode's random buildings (obstacles.random_buildings).
  std::vector<Polygon> polygons_;
};

}  // namespace uavarena
