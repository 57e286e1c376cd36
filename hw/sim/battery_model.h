// The flight battery and what it does to thrust (§6.4.1): the charge drains with the thrust
// drawn, and the force one normalised thrust unit produces falls with the charge (lower voltage,
// slower rotors). The thrust gain of (6.7) is that force over the vehicle's total mass, so it
// also changes with payload: k_t = f(b) / m.
//
// Units: charge in % (0-100), time in s, force in N, mass in kg, thrust command normalised 0-100.
#pragma once

namespace sortie::hw::sim {

struct BatteryModelConfig {
  double initial_percent = 100.0;
  // Drain = idle + per_unit_thrust * command: about 18 min of hover at command ~50 (Matrice 100
  // with a TB47D battery and a 0.2 kg arm), 0.0925 %/s.
  double idle_drain_percent_per_s = 0.005;
  double drain_percent_per_s_per_thrust_unit = 0.00175;
};

class BatteryModel {
 public:
  explicit BatteryModel(BatteryModelConfig config = {});

  // Drains for `duration_s` at the given thrust command (0-100, clamped); never below 0 %.
  void Drain(double duration_s, double thrust_command);
  // A sudden drop (battery sag fault), percentage points; never below 0 %.
  void Sag(double drop_percent);
  double percent() const { return percent_; }

 private:
  BatteryModelConfig config_;
  double percent_;
};

// Voltage sag under load (world/plant.h BatterySagConfig): off unless enabled.
struct LoadSagConfig {
  bool enabled = false;
  double internal_resistance_ohm = 0.03;
  double nominal_voltage_v = 22.2;
  double hover_current_a = 13.5;
  double hover_force_n = 25.4;  // the force at which hover_current_a flows (vehicle weight)
};

struct ThrustModelConfig {
  // Force of one normalised unit at full charge: the 2.59 kg vehicle hovers at ~49 at 100 %,
  // k_t ≈ 0.2 (m/s^2)/unit as controllers' defaults assume.
  double force_per_unit_full_n = 0.52;
  // Fraction of that force lost at 0 % charge (linear in between): Figure 6.5's downward trend.
  double loss_at_empty = 0.15;
  double max_command = 100.0;
  LoadSagConfig load_sag;
};

class ThrustModel {
 public:
  explicit ThrustModel(ThrustModelConfig config = {});

  // Rotor force (N) for a thrust command (clamped to [0, max]) at a charge, after the load sag:
  // the current I = I_h (F₀ / F_h)^1.5 (F₀ the force without sag; momentum theory, P ∝ T^1.5)
  // drops the pack voltage by I R, and thrust at a fixed throttle scales with V²:
  // F = F₀ (1 − I R / V)².
  double Force(double thrust_command, double battery_percent) const;
  // The load-sag factor (1 − I R / V)² at a force without sag (1 when off).
  double SagFactor(double unsagged_force_n) const;
  // f(b): N per unit.
  double ForcePerUnit(double battery_percent) const;
  // k_t of (6.7) for a total mass, (m/s^2) per unit, at the throttle `thrust_command` (the load
  // sag makes k_t depend on it; without sag any command gives the same k_t).
  double ThrustGain(double battery_percent, double total_mass_kg,
                    double thrust_command = 50.0) const;
  // The command that holds a level vehicle of that mass in hover: g / k_t.
  double HoverCommand(double battery_percent, double total_mass_kg, double gravity) const;

  const ThrustModelConfig& config() const { return config_; }

 private:
  ThrustModelConfig config_;
};

}  // namespace sortie::hw::sim
