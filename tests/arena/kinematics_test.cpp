// Velocity sets (arena/kinematics.h): sizes, speed spacing, fixed-wing limits and the
// acceleration limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "arena/kinematics.h"
#include "arena/rng.h"

namespace uavarena {
namespace {

double wrap(double a) {
  return std::atan2(std::sin(a), std::cos(a));
}

TEST(VelocitySet, RotaryDefaultIsCrowdNavsEightyOne) {
  KinematicsConfig k;
  VelocitySet set(k, 1.0);
  EXPECT_EQ(set.airframe(), Airframe::kRotaryWing);
  EXPECT_EQ(set.size(), 5 * 16 + 1);
  EXPECT_EQ(set.speed(0), 0.0);  // hover
  EXPECT_EQ(set.commanded_velocity(0, 1.3, 0.4), Vec2::Zero());
}

TEST(VelocitySet, RotarySizesFollowConfig) {
  for (int s : {1, 2, 3, 7}) {
    for (int h : {1, 4, 8, 32}) {
      KinematicsConfig k;
      k.speed_count = s;
      k.heading_count = h;
      EXPECT_EQ(VelocitySet(k, 0.5).size(), s * h + 1) << s << " x " << h;
    }
  }
}

TEST(VelocitySet, RotarySpeedsExponentiallySpacedUpToMax) {
  KinematicsConfig k;
  k.max_speed_mps = 17.0;
  VelocitySet set(k, 1.0);
  const int S = k.speed_count, H = k.heading_count;
  std::vector<double> speeds;
  for (int s = 0; s < S; ++s) {
    // Every heading of one speed shares it.
    for (int h = 0; h < H; ++h) EXPECT_DOUBLE_EQ(set.speed(1 + s * H + h), set.speed(1 + s * H));
    speeds.push_back(set.speed(1 + s * H));
  }
  EXPECT_NEAR(speeds.back(), k.max_speed_mps, 1e-12);
  for (int s = 0; s < S; ++s) {
    // CrowdNav: (exp((s + 1) / S) - 1) / (e - 1) * v_max.
    EXPECT_NEAR(speeds[s], (std::exp((s + 1.0) / S) - 1.0) / (std::exp(1.0) - 1.0) * 17.0, 1e-12);
    EXPECT_GT(speeds[s], 0.0);
    if (s > 0) {
      EXPECT_GT(speeds[s], speeds[s - 1]);
      // Exponential spacing: the gaps grow by the constant factor exp(1/S).
      if (s > 1) {
        EXPECT_NEAR((speeds[s] - speeds[s - 1]) / (speeds[s - 1] - speeds[s - 2]),
                    std::exp(1.0 / S), 1e-9);
      }
    }
  }
}

TEST(VelocitySet, RotaryHeadingsEvenAndRelativeToFrame) {
  KinematicsConfig k;
  VelocitySet set(k, 1.0);
  const int H = k.heading_count;
  for (int h = 0; h < H; ++h) EXPECT_NEAR(set.angle(1 + h), 2 * M_PI * h / H, 1e-12);
  // Action 1 + s*H (heading 0) points along the frame's x-axis whatever the current heading.
  const double frame = 0.7;
  Vec2 v = set.commanded_velocity(set.size() - H, frame, -2.0);
  EXPECT_NEAR(v.norm(), k.max_speed_mps, 1e-12);
  EXPECT_NEAR(wrap(std::atan2(v.y(), v.x()) - frame), 0.0, 1e-12);
  // Heading h turns by 2 pi h / H from it.
  Vec2 w = set.commanded_velocity(set.size() - H + 4, frame, -2.0);
  EXPECT_NEAR(wrap(std::atan2(w.y(), w.x()) - frame - 2 * M_PI * 4 / H), 0.0, 1e-12);
}

TEST(VelocitySet, FixedWingSizeSpeedsAndNoHover) {
  KinematicsConfig k;
  k.airframe = "fixed";
  k.speed_count = 3;
  k.heading_count = 7;
  k.min_speed_mps = 9.0;
  k.max_speed_mps = 21.0;
  VelocitySet set(k, 1.0);
  EXPECT_EQ(set.airframe(), Airframe::kFixedWing);
  EXPECT_EQ(set.size(), 3 * 7);  // S x H, no hover
  std::set<double> speeds;
  for (int a = 0; a < set.size(); ++a) {
    EXPECT_GE(set.speed(a), k.min_speed_mps - 1e-12);
    EXPECT_LE(set.speed(a), k.max_speed_mps + 1e-12);
    EXPECT_GT(set.speed(a), 0.0);
    EXPECT_GT(set.commanded_velocity(a, 0.3, 1.1).norm(), 0.0);
    speeds.insert(set.speed(a));
  }
  EXPECT_EQ(speeds.size(), 3u);
  EXPECT_NEAR(*speeds.begin(), 9.0, 1e-12);
  EXPECT_NEAR(*speeds.rbegin(), 21.0, 1e-12);
}

TEST(VelocitySet, FixedWingHeadingChangeWithinTurnRate) {
  for (double dt : {0.5, 1.0, 2.0}) {
    KinematicsConfig k;
    k.airframe = "fixed";
    k.max_turn_rate_dps = 30.0;
    VelocitySet set(k, dt);
    const double max_turn = 30.0 * M_PI / 180.0 * dt;
    double lo = 1e9, hi = -1e9;
    for (int a = 0; a < set.size(); ++a) {
      for (double heading : {-3.0, 0.0, 0.4, 2.9}) {
        Vec2 v = set.commanded_velocity(a, /*frame_angle=*/1.234, heading);
        double change = wrap(std::atan2(v.y(), v.x()) - heading);
        EXPECT_LE(std::abs(change), max_turn + 1e-9) << "dt " << dt << " action " << a;
        EXPECT_NEAR(change, set.angle(a), 1e-9);
      }
      lo = std::min(lo, set.angle(a));
      hi = std::max(hi, set.angle(a));
    }
    // The set spans the whole turn-rate range, symmetrically.
    EXPECT_NEAR(lo, -max_turn, 1e-12);
    EXPECT_NEAR(hi, max_turn, 1e-12);
  }
}

TEST(VelocitySet, FixedWingIgnoresFrameAngle) {
  KinematicsConfig k;
  k.airframe = "fixed";
  VelocitySet set(k, 1.0);
  for (int a = 0; a < set.size(); a += 5)
    EXPECT_TRUE(set.commanded_velocity(a, 0.0, 0.5).isApprox(set.commanded_velocity(a, 2.0, 0.5)));
}

TEST(VelocitySet, AccelerationLimitClipsVelocityChange) {
  KinematicsConfig k;
  k.max_accel_mps2 = 3.0;
  const double dt = 0.5;  // a_max dt = 1.5 m/s
  VelocitySet set(k, dt);
  Rng rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    int a = static_cast<int>(rng.index(set.size()));
    Vec2 current(rng.uniform(-20, 20), rng.uniform(-20, 20));
    double frame = rng.uniform(-M_PI, M_PI);
    Vec2 target = set.commanded_velocity(a, frame, 0.0);
    Vec2 next = set.next_velocity(a, current, frame, 0.0);
    double dv = (next - current).norm();
    EXPECT_LE(dv, 3.0 * dt + 1e-9);
    if ((target - current).norm() <= 1.5) {
      EXPECT_LT((next - target).norm(), 1e-12);
    } else {
      // Clipped along the direction toward the target, to exactly a_max dt.
      EXPECT_NEAR(dv, 1.5, 1e-9);
      Vec2 u = (target - current).normalized(), w = (next - current).normalized();
      EXPECT_NEAR(u.dot(w), 1.0, 1e-9);
    }
  }
}

TEST(VelocitySet, NoAccelerationLimitByDefault) {
  KinematicsConfig k;
  VelocitySet set(k, 1.0);
  Vec2 v = set.next_velocity(set.size() - 1, Vec2(-20, 0), 0.0, M_PI);
  EXPECT_TRUE(v.isApprox(set.commanded_velocity(set.size() - 1, 0.0, M_PI)));
}

}  // namespace
}  // namespace uavarena
