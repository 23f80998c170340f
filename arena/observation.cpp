#include "arena/observation.h"

#include <sstream>
#include <stdexcept>

#include "arena/kinematics.h"

namespace uavarena {

ObservationLayout::ObservationLayout(Role role, const ObservationSpec& spec)
    : role_(role), spec_(spec) {
  add("self", 1,
      {"goal_distance", "vx", "vy", "radius", "max_speed", "heading_cos", "heading_sin", "speed"});
  add("uavs", spec.max_uavs, {"mask", "px", "py", "vx", "vy", "radius", "gap"});
  if (role == Role::kCollector) {
    add("devices", spec.max_devices,
        {"mask", "px", "py", "active", "associated", "rx_margin", "remaining"});
    add("obstacles", spec.max_obstacles, {"mask", "px", "py"});
    // Only when asked for, so that the layouts made before the block stay as they were.
    if (spec.max_buildings > 0)
      add("buildings", spec.max_buildings,
          {"mask", "circle", "x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4", "radius"});
    add("time", 1, {"time_left", "slack", "data_left"});
    add("jammer_trace", spec.jammer_history, {"mask", "px", "py"});
    add("peers", spec.max_peers,
        {"mask", "px", "py", "vx", "vy", "radius", "goal_px", "goal_py", "data_left"});
    if (spec.action_mask != ActionMask::kNone) add("legal_actions", spec.mask_actions, {"legal"});
  } else {
    add("collector_trace", spec.jammer_history, {"mask", "px", "py", "vx", "vy", "associated"});
    add("devices", spec.max_devices, {"mask", "px", "py", "active", "associated"});
    add("obstacles", spec.max_obstacles, {"mask", "px", "py"});
    add("time", 1, {"time_left", "slack", "collector_data_left"});
    if (spec.collector_record)
      add("collector_record", 1,
          {"seen", "px", "py", "vx", "vy", "age", "served_mask", "served_px", "served_py",
           "served_now"});
    if (spec.action_mask != ActionMask::kNone) add("legal_actions", spec.mask_actions, {"legal"});
  }
}

void ObservationLayout::add(const std::string& name, int count, std::vector<std::string> fields) {
  int width = static_cast<int>(fields.size());
  blocks_.push_back({name, size_, count, width, std::move(fields)});
  size_ += count * width;
}

const ObservationBlock& ObservationLayout::block(const std::string& name) const {
  for (const ObservationBlock& b : blocks_)
    if (b.name == name) return b;
  throw std::out_of_range("observation layout has no block '" + name + "'");
}

int ObservationLayout::offset(const std::string& name, int record, const std::string& field) const {
  const ObservationBlock& b = block(name);
  for (int f = 0; f < b.width; ++f)
    if (b.fields[f] == field) return b.offset + record * b.width + f;
  throw std::out_of_range("observation block '" + name + "' has no field '" + field + "'");
}

int ObservationLayout::legal_actions_offset() const {
  for (const ObservationBlock& b : blocks_)
    if (b.name == "legal_actions") return b.offset;
  return -1;
}

std::string ObservationLayout::describe() const {
  std::ostringstream out;
  out << role_name(role_) << " observation, " << size_ << " floats\n";
  for (const ObservationBlock& b : blocks_) {
    out << "  [" << b.offset << ", " << b.offset + b.count * b.width << ") " << b.name << " "
        << b.count << " x (";
    for (int f = 0; f < b.width; ++f) out << (f ? ", " : "") << b.fields[f];
    out << ")\n";
  }
  return out.str();
}

const char* action_mask_name(ActionMask m) {
  switch (m) {
    case ActionMask::kGeometry:
      return "geometry";
    case ActionMask::kTraffic:
      return "traffic";
    case ActionMask::kNone:
      break;
  }
  return "none";
}

ActionMask parse_action_mask(const std::string& text) {
  for (ActionMask m : {ActionMask::kNone, ActionMask::kGeometry, ActionMask::kTraffic})
    if (text == action_mask_name(m)) return m;
  throw std::invalid_argument("unknown action mask '" + text + "' (none, geometry or traffic)");
}

std::optional<std::string> map_layout(const ObservationLayout& from, const ObservationLayout& to,
                                      std::vector<int>* columns) {
  if (from.role() != to.role())
    return std::string("a ") + role_name(from.role()) + " layout cannot become a " +
           role_name(to.role()) + "'s";
  if (columns) columns->assign(static_cast<size_t>(from.size()), -1);
  for (const ObservationBlock& b : from.blocks()) {
    if (b.count == 0) continue;
    const ObservationBlock* t = nullptr;
    for (const ObservationBlock& candidate : to.blocks())
      if (candidate.name == b.name) t = &candidate;
    if (!t) return "block '" + b.name + "' is not in this layout";
    if (t->fields != b.fields) return "block '" + b.name + "' has other fields here";
    if (t->count < b.count || (b.name == "legal_actions" && t->count != b.count))
      return "block '" + b.name + "' has " + std::to_string(b.count) + " records, this layout " +
             std::to_string(t->count);
    if (columns)
      for (int k = 0; k < b.count * b.width; ++k) (*columns)[b.offset + k] = t->offset + k;
  }
  return std::nullopt;
}

namespace {

// The fields both roles' layouts take from the config, with the role's airframe and flags.
ObservationSpec shared_spec(const ScenarioConfig& c, const KinematicsConfig& airframe,
                            const std::string& action_mask, double mask_horizon_s) {
  ObservationSpec s;
  s.max_uavs = c.obs_max_uavs;
  s.max_devices = c.obs_max_devices;
  s.active_devices_first = c.obs_device_order == "active_first";
  s.boundary_in_obstacles = c.obs_boundary;
  s.action_mask = parse_action_mask(action_mask);
  if (s.action_mask != ActionMask::kNone) {
    s.mask_actions = VelocitySet(airframe, c.step_s).size();
    s.mask_clearance_m = c.obs_action_mask_clearance_m;
    s.mask_horizon_s = mask_horizon_s;
  }
  return s;
}

}  // namespace

ObservationSpec collector_spec(const ScenarioConfig& c) {
  ObservationSpec s = shared_spec(c, c.collector, c.obs_action_mask, c.obs_action_mask_horizon_s);
  s.jammer_history = c.obs_jammer_history;
  s.max_peers = c.obs_max_peers;
  s.max_buildings = c.obs_max_buildings;
  return s;
}

ObservationSpec jammer_spec(const ScenarioConfig& c) {
  ObservationSpec s =
      shared_spec(c, c.jammer, c.obs_jammer_action_mask, c.obs_jammer_action_mask_horizon_s);
  s.jammer_history = c.jammer_obs_history;
  s.max_peers = 0;
  s.collector_record = c.obs_jammer_record;
  return s;
}

}  // namespace uavarena
