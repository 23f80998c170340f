#include "arena/kinematics.h"

#include <cmath>

namespace uavarena {

VelocitySet::VelocitySet(const KinematicsConfig& k, double step_s)
    : airframe_(k.airframe_kind()), max_delta_v_(k.max_accel_mps2 * step_s) {
  const int S = k.speed_count, H = k.heading_count;
  if (airframe_ == Airframe::kRotaryWing) {
    speeds_.push_back(0.0);
    angles_.push_back(0.0);
    for (int s = 0; s < S; ++s) {
      double v = (std::exp((s + 1.0) / S) - 1.0) / (M_E - 1.0) * k.max_speed_mps;
      for (int h = 0; h < H; ++h) {
        speeds_.push_back(v);
        angles_.push_back(2.0 * M_PI * h / H);
      }
    }
  } else {
    double max_turn = k.max_turn_rate_dps * M_PI / 180.0 * step_s;
    for (int s = 0; s < S; ++s) {
      double v = S == 1 ? k.max_speed_mps
                        : k.min_speed_mps + (k.max_speed_mps - k.min_speed_mps) * s / (S - 1.0);
      for (int h = 0; h < H; ++h) {
        speeds_.push_back(v);
        angles_.push_back(H == 1 ? 0.0 : -max_turn + 2.0 * max_turn * h / (H - 1.0));
      }
    }
  }
}

Vec2 VelocitySet::commanded_velocity(int action, double frame_angle, double heading) const {
  double direction = airframe_ == Airframe::kRotaryWing ? frame_angle + angles_[action]
                                                        : heading + angles_[action];
  return speeds_[action] * Vec2(std::cos(direction), std::sin(direction));
}

Vec2 VelocitySet::next_velocity(int action, const Vec2& current, double frame_angle,
                                double heading) const {
  Vec2 target = commanded_velocity(action, frame_angle, heading);
  if (max_delta_v_ <= 0) return target;
  Vec2 delta = target - current;
  double norm = delta.norm();
  if (norm <= max_delta_v_) return target;
  return current + delta * (max_delta_v_ / norm);
}

}  // namespace uavarena
