// SINR at the collector with the jammer's interference, against values worked out by hand
// from docs/model.md, and no interference beyond the physics.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "arena/channel.h"
#include "arena/world.h"
#include "tests/support/worlds.h"

namespace uavarena {
namespace {

// One device directly below a hovering collector, no traffic. With a jammer distance: the
// jammer scenario, the jammer hovering that far away (same altitude: the air-to-air link is
// horizontal); without: the single scenario.
World hover_over_device(std::optional<double> jammer_distance_m, double size_m = 1000) {
  ScenarioConfig c = *scenario_preset(jammer_distance_m ? "jammer" : "single");
  c.size_m = size_m;
  c.traffic_count = 0;
  c.iot_count = 1;
  World w = test_support::reset_world(c, 3);
  w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
  w.set_device_position_for_test(0, {500, 500});
  if (jammer_distance_m) {
    const double x = 500 + *jammer_distance_m;
    w.set_jammer_for_test({x, 500}, {0, 0}, {x, 900});
  }
  int32_t hover = 0;
  w.step(&hover, 0);
  return w;
}

TEST(JammerSinr, MatchesHandComputedValue) {
  // Device below: rx = -10 - 79.4689 = -89.4689 dBm. Noise -107 dBm = 1.99526e-11 mW.
  // Jammer 300 m away: -10 - FSPL(300 m) = -10 - 88.0108 = -98.0108 dBm = 1.58095e-10 mW.
  // S = 10^(-8.94689) = 1.13009e-9 mW.
  // SINR = 1.13009e-9 / (1.99526e-11 + 1.58095e-10) = 1.13009e-9 / 1.78048e-10 = 6.3471
  //      = 8.0258 dB (above the 5 dB threshold).
  World w = hover_over_device(300.0);
  EXPECT_NEAR(w.collector_sinr_db(0), 8.0258, 0.02);  // 0.01 dB from the 1 m channel table
}

TEST(JammerSinr, NearJammerCutsTheLink) {
  // Jammer 100 m away: -10 - 78.4684 = -88.4684 dBm, stronger than the device: SINR < 0 dB.
  World w = hover_over_device(100.0);
  EXPECT_EQ(w.collector_sinr_db(0), -std::numeric_limits<double>::infinity());  // no association
  EXPECT_FALSE(w.devices()[0].associated);
}

TEST(JammerSinr, FarJammerChangesSinrByLessThanATenthOfADb) {
  // 7 km away (in an 8 km world) the interference is -10 - 115.4 = -125.4 dBm, 18 dB below
  // the noise: SINR falls by 10 log10(1 + 10^-1.84) = 0.063 dB.
  const World far = hover_over_device(7000.0, 8000.0);
  const World alone = hover_over_device(std::nullopt, 8000.0);
  ASSERT_TRUE(std::isfinite(alone.collector_sinr_db(0)));
  EXPECT_LT(std::abs(far.collector_sinr_db(0) - alone.collector_sinr_db(0)), 0.1);
  EXPECT_GT(alone.collector_sinr_db(0), far.collector_sinr_db(0));  // but it does interfere
}

}  // namespace
}  // namespace uavarena
