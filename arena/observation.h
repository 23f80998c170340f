// Observation layouts: the named, fixed-length float vectors that collectors and the jammer
// act on. A layout is fully determined by a few sizes (K nearest UAVs, device slots, jammer
// history, peers), which a checkpoint stores, so the arena can build the observation a
// policy was trained on in any scenario where it makes sense. Field-by-field meaning, frame
// and normalisation: docs/model.md, "Observation".
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arena/scenario_config.h"

namespace uavarena {

enum class ActionMask { kNone, kGeometry, kTraffic };
// "none" / "geometry" / "traffic": the spelling of obs.action_mask and of sidecars.
const char* action_mask_name(ActionMask m);
// Throws std::invalid_argument for another text.
ActionMask parse_action_mask(const std::string& text);

// The sizes that fix a layout.
struct ObservationSpec {
  int max_uavs = 6;
  int max_devices = 40;
  int max_obstacles = 2;
  int jammer_history = 0;  // collector: tau jammer positions; jammer: tau collector vectors
  int max_peers = 0;       // collector only
  // Collector only: block "buildings", the nearest obstacles and no-fly zones whole (a map,
  // not limited by sensing). 0 for checkpoints made before it existed.
  int max_buildings = 0;
  // Device slots list the devices with data left first (nearest first), then the finished
  // ones; false = all devices nearest first, the order of checkpoints made before this
  // option existed (their sidecars lack the field). Active-first puts the nearest device
  // worth visiting in slot 0, so a network need not search 40 slots for it.
  bool active_devices_first = true;
  // The nearest point of the area boundary within sensing range competes with obstacles and
  // no-fly zones for the obstacle slots (leaving the area ends the mission like an obstacle
  // does). False for checkpoints made before this option existed.
  bool boundary_in_obstacles = true;
  // One legal-action flag per action at the end of the state (block "legal_actions"), which
  // a D3QN learner masks its argmax and exploration with. A flag is 1 when the move keeps the
  // UAV in the area and clear of obstacles and no-fly zones (kGeometry), and with kTraffic
  // also at least `mask_clearance_m` clear of every sensed UAV assumed to fly on at its
  // current velocity (for the jammer: the T2 UAVs and the collectors). Never all 0
  // (docs/model.md, "Legal actions").
  ActionMask action_mask = ActionMask::kNone;
  int mask_actions = 0;  // size of the agent's action set when action_mask != kNone
  double mask_clearance_m = 0;
  // Traffic flags only: how long a move must stay clear of the sensed UAVs, each holding its
  // velocity. 0 = one step (a move clear for the step is legal). Longer horizons grade the
  // moves: clear for the whole horizon, else clear for the step, else inside the area. Set
  // for the jammer (obs.jammer_action_mask_horizon_s): slower than the traffic, it is cornered
  // by a one-step check (docs/decisions.md, "The jammer's flags look ahead"). 0 for
  // checkpoints made before it existed.
  double mask_horizon_s = 0;
  // Jammer only: the "collector_record" block (last sensed collector, the served device).
  // False for checkpoints made before it existed.
  bool collector_record = false;

  bool operator==(const ObservationSpec& o) const {
    return max_uavs == o.max_uavs && max_devices == o.max_devices &&
           max_obstacles == o.max_obstacles && jammer_history == o.jammer_history &&
           max_peers == o.max_peers && active_devices_first == o.active_devices_first &&
           boundary_in_obstacles == o.boundary_in_obstacles && action_mask == o.action_mask &&
           mask_actions == o.mask_actions && mask_clearance_m == o.mask_clearance_m &&
           mask_horizon_s == o.mask_horizon_s && collector_record == o.collector_record &&
           max_buildings == o.max_buildings;
  }
};

enum class Role { kCollector, kJammer };

// "collector" / "jammer": how configs, sidecars, manifests and reports spell a role.
inline const char* role_name(Role r) {
  return r == Role::kCollector ? "collector" : "jammer";
}

// One named block of consecutive floats: `count` records of `width` floats each.
struct ObservationBlock {
  std::string name;
  int offset;
  int count;
  int width;
  std::vector<std::string> fields;  // names of the `width` floats of one record
};

class ObservationLayout {
 public:
  ObservationLayout(Role role, const ObservationSpec& spec);

  Role role() const { return role_; }
  const ObservationSpec& spec() const { return spec_; }
  int size() const { return size_; }
  const std::vector<ObservationBlock>& blocks() const { return blocks_; }
  // The block with this name; throws std::out_of_range if there is none.
  const ObservationBlock& block(const std::string& name) const;
  // Offset of field `field` of record `record` in block `name`.
  int offset(const std::string& name, int record, const std::string& field) const;
  // Where the "legal_actions" flags start, or -1 when the layout has none: a D3QN network's
  // legal_actions_offset.
  int legal_actions_offset() const;
  // Human-readable table (one line per block), for docs and `uavarena train --help`.
  std::string describe() const;

  // Widths of the records, shared with the writer in world.cpp.
  static constexpr int kSelfWidth = 8;
  static constexpr int kUavWidth = 7;
  static constexpr int kDeviceWidth = 7;
  static constexpr int kObstacleWidth = 3;
  static constexpr int kBuildingWidth = 11;
  static constexpr int kTimeWidth = 3;
  static constexpr int kJammerTraceWidth = 3;
  static constexpr int kPeerWidth = 9;
  static constexpr int kCollectorTraceWidth = 6;
  static constexpr int kJammerDeviceWidth = 5;
  static constexpr int kCollectorRecordWidth = 10;

 private:
  void add(const std::string& name, int count, std::vector<std::string> fields);
  Role role_;
  ObservationSpec spec_;
  int size_ = 0;
  std::vector<ObservationBlock> blocks_;
};

// Where each float of layout `from` lies in layout `to`, for a warm start across layouts:
// every block of `from` must be in `to` with the same fields and at least as many records
// (exactly as many legal-action flags). Fills `columns` (index in `to` of each float of
// `from`) and returns nothing, or returns why the first block that cannot be mapped cannot.
std::optional<std::string> map_layout(const ObservationLayout& from, const ObservationLayout& to,
                                      std::vector<int>* columns = nullptr);

// The layouts a scenario config asks for.
ObservationSpec collector_spec(const ScenarioConfig& c);
ObservationSpec jammer_spec(const ScenarioConfig& c);

}  // namespace uavarena
