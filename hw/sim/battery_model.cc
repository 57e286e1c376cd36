#include "hw/sim/battery_model.h"

#include <algorithm>
#include <cmath>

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

double ThrustModel::SagFactor(double unsagged_force_n) const {
  const LoadSagConfig& sag = config_.load_sag;
  if (!sag.enabled || !(unsagged_force_n > 0.0)) return 1.0;
  const double current = sag.hover_current_a * std::pow(unsagged_force_n / sag.hover_force_n, 1.5);
  const double ratio =
      std::clamp(1.0 - current * sag.internal_resistance_ohm / sag.nominal_voltage_v, 0.0, 1.0);
  return ratio * ratio;
}

double ThrustModel::Force(double thrust_command, double battery_percent) const {
  const double unsagged =
      ForcePerUnit(battery_percent) * std::clamp(thrust_command, 0.0, config_.max_command);
  return unsagged * SagFactor(unsagged);
}

double ThrustModel::ThrustGain(double battery_percent, double total_mass_kg,
                               double thrust_command) const {
  // (6.7): a = k_t R e3 u + g, k_t = F(u) / (m u).
  const double command = std::clamp(thrust_command, 1e-3, config_.max_command);
  return Force(command, battery_percent) / (command * total_mass_kg);
}

double ThrustModel::HoverCommand(double battery_percent, double total_mass_kg,
                                 double gravity) const {
  double command = gravity / ThrustGain(battery_percent, total_mass_kg);
  for (int i = 0; i < 3; ++i)
    command = gravity / ThrustGain(battery_percent, total_mass_kg, command);
  return command;
}

}  // namespace sortie::hw::sim
