#include "arena/channel.h"

#include <algorithm>
#include <cmath>

namespace uavarena {

double free_space_loss_db(double distance_m, double carrier_hz) {
  double d = std::max(distance_m, 1.0);
  return 20.0 * std::log10(4.0 * M_PI * carrier_hz * d / kSpeedOfLight);
}

double los_probability(double elevation_deg, double a, double b) {
  return 1.0 / (1.0 + a * std::exp(-b * (elevation_deg - a)));
}

double air_to_ground_loss_db(double horizontal_m, const ScenarioConfig& c) {
  double h = c.altitude_m;
  double d = std::sqrt(horizontal_m * horizontal_m + h * h);
  double elevation_deg = std::atan2(h, horizontal_m) * 180.0 / M_PI;
  double p_los = los_probability(elevation_deg, c.los_a, c.los_b);
  return free_space_loss_db(d, c.carrier_hz) + p_los * c.los_excess_db +
         (1.0 - p_los) * c.nlos_excess_db;
}

double noise_power_dbm(const ScenarioConfig& c) {
  return c.noise_psd_dbm_per_hz + 10.0 * std::log10(c.bandwidth_hz) + c.noise_figure_db;
}

ChannelModel::ChannelModel(const ScenarioConfig& c)
    : noise_mw(dbm_to_mw(noise_power_dbm(c))),
      noise_dbm(noise_power_dbm(c)),
      threshold_linear(dbm_to_mw(c.sinr_threshold_db)),
      config_(&c) {
  int n = static_cast<int>(std::ceil(c.size_m * std::sqrt(2.0))) + 2;
  rx_table_dbm_.resize(n);
  for (int k = 0; k < n; ++k) rx_table_dbm_[k] = device_rx_dbm(k);
}

double ChannelModel::device_rx_dbm(double horizontal_m) const {
  return config_->iot_tx_power_dbm - air_to_ground_loss_db(horizontal_m, *config_);
}

double ChannelModel::device_rx_dbm_fast(double horizontal_m) const {
  double x = horizontal_m < 0 ? 0 : horizontal_m;
  size_t k = static_cast<size_t>(x);
  if (k + 1 >= rx_table_dbm_.size()) return device_rx_dbm(horizontal_m);
  double f = x - static_cast<double>(k);
  return rx_table_dbm_[k] + f * (rx_table_dbm_[k + 1] - rx_table_dbm_[k]);
}

double ChannelModel::jammer_rx_mw(double distance_m) const {
  return dbm_to_mw(config_->jammer_tx_power_dbm -
                   free_space_loss_db(distance_m, config_->carrier_hz));
}

double ChannelModel::rate_bps(double sinr_linear) const {
  if (sinr_linear < threshold_linear) return 0.0;
  return config_->bandwidth_hz * std::log2(1.0 + sinr_linear);
}

}  // namespace uavarena
