#include "players/steering.h"

#include <algorithm>

namespace uavarena {

Vec2 seek(const Vec2& target, double max_speed, double step_s) {
  double d = target.norm();
  if (d < 1e-9) return Vec2::Zero();
  return target / d * std::min(max_speed, d / step_s);
}

Vec2 repel(const float* obs, const ObservationLayout& layout, const ScenarioConfig& c,
           double sensing_radius, double max_speed, Vec2 desired) {
  const ObservationBlock& uavs = layout.block("uavs");
  const double range = 3.0 * max_speed * c.step_s;
  for (int k = 0; k < uavs.count; ++k) {
    const float* s = obs + uavs.offset + k * uavs.width;
    if (s[0] < 0.5f) break;  // slots are sorted, empties last
    Vec2 rel = read2(s + 1) * sensing_radius;
    double gap = s[6] * sensing_radius;
    if (gap >= range || rel.norm() < 1e-9) continue;
    desired -= rel.normalized() * max_speed * (range - gap) / range * 1.5;
  }
  double n = desired.norm();
  return n > max_speed ? Vec2(desired * (max_speed / n)) : desired;
}

}  // namespace uavarena
