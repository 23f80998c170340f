#include <gtest/gtest.h>

#include <cmath>

#include "arena/channel.h"

namespace uavarena {
namespace {

// Values below were worked out by hand from the formulas in docs/model.md with the default
// config (2 GHz, 100 m altitude, a = 9.61, b = 0.16, 1/20 dB excess, -174 dBm/Hz, 1 MHz, 7 dB).
TEST(Channel, FreeSpaceLossAtOneKilometre) {
  // 20 log10(4 pi * 2e9 * 1000 / 299792458) = 20 log10(83833.0) = 98.4684
  EXPECT_NEAR(free_space_loss_db(1000.0, 2e9), 98.4684, 1e-3);
}

TEST(Channel, LosProbabilityOverheadAndLow) {
  // theta = 90: 1 / (1 + 9.61 exp(-0.16 * 80.39)) = 1 / (1 + 9.61 * 2.6e-6) = 0.999975
  EXPECT_NEAR(los_probability(90.0, 9.61, 0.16), 0.999975, 1e-5);
  // theta = 9.61: 1 / (1 + 9.61) = 0.094251
  EXPECT_NEAR(los_probability(9.61, 9.61, 0.16), 1.0 / 10.61, 1e-9);
}

TEST(Channel, NoisePower) {
  ScenarioConfig c;
  EXPECT_NEAR(noise_power_dbm(c), -174.0 + 60.0 + 7.0, 1e-12);
}

TEST(Channel, AirToGroundLossAtTwoDistances) {
  ScenarioConfig c;
  // Directly below: d = 100, FSPL = 78.4684, P_LoS = 0.999975 -> excess 1.0005 -> 79.4689
  EXPECT_NEAR(air_to_ground_loss_db(0.0, c), 79.4689, 1e-3);
  // r = 185: d = 210.297, theta = 28.393 deg, FSPL = 84.9251,
  // P_LoS = 1/(1 + 9.61 exp(-0.16*18.783)) = 0.67754, excess = 0.67754 + 0.32246*20 = 7.1268
  EXPECT_NEAR(air_to_ground_loss_db(185.0, c), 84.9251 + 7.1268, 1e-3);
}

TEST(Channel, DeviceHeardFromAbout185Metres) {
  ScenarioConfig c;
  ChannelModel ch(c);
  double snr_db = ch.device_rx_dbm(185.0) - ch.noise_dbm;
  EXPECT_NEAR(snr_db, c.sinr_threshold_db, 0.1);
  EXPECT_GT(ch.rate_bps(dbm_to_mw(snr_db + 0.2)), 0.0);
  EXPECT_EQ(ch.rate_bps(dbm_to_mw(snr_db - 0.2)), 0.0);
}

TEST(Channel, RateIsShannonAboveThresholdAndZeroBelow) {
  ScenarioConfig c;
  ChannelModel ch(c);
  EXPECT_NEAR(ch.rate_bps(10.0), 1e6 * std::log2(11.0), 1e-6);  // 10 dB >= 5 dB
  EXPECT_EQ(ch.rate_bps(3.0), 0.0);                             // 4.77 dB < 5 dB
}

TEST(Channel, FastTableMatchesExactWithinHundredthOfDb) {
  ScenarioConfig c;
  ChannelModel ch(c);
  double worst = 0;
  for (double r = 0; r < 1400; r += 0.37)
    worst = std::max(worst, std::abs(ch.device_rx_dbm_fast(r) - ch.device_rx_dbm(r)));
  EXPECT_LT(worst, 0.01);
}

TEST(Channel, JammerFreeSpaceLink) {
  ScenarioConfig c;
  ChannelModel ch(c);
  // -10 dBm - FSPL(200 m) = -10 - 84.4890 = -94.4890 dBm
  EXPECT_NEAR(mw_to_dbm(ch.jammer_rx_mw(200.0)), -94.4890, 1e-3);
}

}  // namespace
}  // namespace uavarena
