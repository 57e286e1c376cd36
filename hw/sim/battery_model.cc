#include "hw/sim/battery_model.h"

#include <algorithm>

namespace sortie::hw::sim {

BatteryModel::BatteryModel(BatteryModelConfig config)
    : config_(config), percent_(std::clamp(config.initial_percent, 0.0, 100.0)) {}

void BatteryModel::Drain(double duration_s, double thrust_command) {
  if (!(duration_s > 0.0)) return;
  const double command = std::clamp(thrust_command, 0.0, 100.0);
  const double rate =
      config_.idle_drain_percent_per_s + config_.drain_percent_per_s_per_thrust_unit * command;
  percent_ = std::max(0.0, percent_ - rate * duration_s);
}

void BatteryModel::Sag(double drop_percent) {
  percent_ = std::clamp(percent_ - std::max(0.0, drop_percent), 0.0, 100.0);
}

ThrustModel::ThrustModel(ThrustModelConfig config) : config_(config) {}

double ThrustModel::ForcePerUnit(double battery_percent) const {
  const double charge = std::clamp(battery_percent, 0.0, 100.0) / 100.0;
  return config_.force_per_unit_full_n * (1.0 - config_.loss_at_empty * (1.0 - charge));
}

double ThrustModel::Force(double thrust_command, double battery_percent) const {
  return ForcePerUnit(battery_percent) * std::clamp(thrust_command, 0.0, config_.max_command);
}

double ThrustModel::ThrustGain(double battery_percent, double total_mass_kg) const {
  return ForcePerUnit(battery_percent) / total_mass_kg;  // (6.7): a = k_t R e3 u + g
}

double ThrustModel::HoverCommand(double battery_percent, double total_mass_kg,
                                 double gravity) const {
  return gravity / ThrustGain(battery_percent, total_mass_kg);
}

}  // namespace sortie::hw::sim
