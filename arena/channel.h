// Air-to-ground channel (probabilistic line of sight, Al-Hourani et al.), the free-space
// air-to-air link the jammer uses, SINR and Shannon rate. Pure functions of geometry and
// config; equations and defaults in docs/model.md ("Channel").
#pragma once

#include <cmath>
#include <vector>

#include "arena/scenario_config.h"

namespace uavarena {

constexpr double kSpeedOfLight = 299792458.0;

inline double dbm_to_mw(double dbm) {
  return std::pow(10.0, dbm / 10.0);
}
inline double mw_to_dbm(double mw) {
  return 10.0 * std::log10(mw);
}

// Free-space path loss 20 log10(4 pi f d / c), in dB; d in metres (clamped to >= 1 m).
double free_space_loss_db(double distance_m, double carrier_hz);

// Probability of line of sight at elevation angle theta (degrees):
// 1 / (1 + a exp(-b (theta - a))).
double los_probability(double elevation_deg, double a, double b);

// Mean air-to-ground path loss in dB between a device on the ground and a UAV at altitude h,
// horizontal distance r: FSPL(d) + P_LoS eta_LoS + (1 - P_LoS) eta_NLoS, d = sqrt(r^2 + h^2).
double air_to_ground_loss_db(double horizontal_m, const ScenarioConfig& c);

// Thermal noise over the bandwidth plus the noise figure, in dBm.
double noise_power_dbm(const ScenarioConfig& c);

// Precomputed per-config constants, so the per-step channel costs a few flops per link.
struct ChannelModel {
  // Keeps a pointer to `c`, which must outlive the model.
  explicit ChannelModel(const ScenarioConfig& c);

  // Received power (dBm) at a UAV from a device at horizontal distance r, exact.
  double device_rx_dbm(double horizontal_m) const;
  // The same from a table at 1 m spacing with linear interpolation (within 0.01 dB of the
  // exact value; see channel_test): the world calls this for every device every step.
  double device_rx_dbm_fast(double horizontal_m) const;
  // Received jammer power at the collector over a free-space air-to-air link (mW).
  double jammer_rx_mw(double distance_m) const;
  // Shannon rate B log2(1 + sinr) in bit/s when SINR >= threshold, else 0.
  double rate_bps(double sinr_linear) const;

  double noise_mw;
  double noise_dbm;
  double threshold_linear;

 private:
  const ScenarioConfig* config_;      // owned by whoever owns this model; outlives it
  std::vector<double> rx_table_dbm_;  // rx_table_dbm_[k] = device_rx_dbm(k metres)
};

}  // namespace uavarena
