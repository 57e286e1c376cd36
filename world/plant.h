// The plant's imperfections: what a real aerial manipulator has that an ideal rigid-body model
// lacks, read from a world file's `[plant]` section (missions/worlds/README.md, docs/plant.md).
// Each effect is a sub-table with `enabled = true|false`; a world file without `[plant]`, and a
// WorldDescription built in code, has every effect off (the ideal plant the unit tests assume).
// Values that are not given take the defaults below, each with where it comes from.
//
// The world/ effects (aerodynamics, the magnet) act inside world::Simulation, which stays free of
// randomness; the seeded ones (turbulence, sensor latency and jitter, attitude bias, package
// placement) are drawn by hw/sim from the trial seed and fed to the simulation.
//
// Units: SI (m, s, kg, N, rad, px).
#pragma once

#include <Eigen/Core>

namespace sortie::world {

// Air density at 20 °C, sea level (ISA), kg/m^3.
inline constexpr double kAirDensity = 1.204;

// Rotor drag (induced drag and blade flapping): a force against the air-relative velocity in the
// rotor plane, proportional to thrust, F = −k_rd T (v_a − (v_a·z_b) z_b). Faessler, Franchi and
// Scaramuzza (RA-L 2018) identify d ≈ 0.3–0.5 s⁻¹ (force per mass per m/s) for a hovering
// quadrotor; per newton of thrust at hover that is k_rd = d / g ≈ 0.03–0.05 s/m.
struct RotorDragConfig {
  bool enabled = false;
  double coefficient_s_per_m = 0.04;  // k_rd, N of drag per N of thrust per m/s
};

// Body (parasitic) drag: F = −½ ρ C_d A |v_a| v_a per body axis. C_d A estimated for a
// Matrice-100-class frame with battery, NUC and arm: ≈ 0.05 m² sideways (1.0 × 0.05 m² frontal
// area), ≈ 0.15 m² vertically (the propeller disks and arms block the flow, C_d ≈ 1.2 flat plate).
struct BodyDragConfig {
  bool enabled = false;
  Eigen::Vector3d cd_area_m2{0.05, 0.05, 0.15};  // body x, y, z
};

// Ground effect (Cheeseman and Bennett 1955): T_IGE / T_OGE = 1 / (1 − (R / 4z)²), z the height
// of the rotor plane over whatever surface lies below it (floor, table, shelf board, package),
// clamped at z = z_min_over_r R where the formula leaves its range. R: the Matrice 100's 13-inch
// propellers (DJI 1345), 0.165 m.
struct GroundEffectConfig {
  bool enabled = false;
  double rotor_radius_m = 0.165;
  double z_min_over_r = 0.5;
};

// Rotor downwash on packages: momentum theory gives the induced velocity at hover
// v_h = √(T / (2 ρ n π R²)); the slipstream contracts to 2 v_h, and beyond `core_length_m` below
// the rotors decays as a round jet (u ∝ 1/d, Pope, Turbulent Flows §5.1) with a Gaussian profile
// of half-width R_eq + spread d (spread 0.1, Pope's ≈ 0.094). A package in the jet feels
// ½ ρ C_d A u² along the jet (C_d 1.05, a cube face-on). The table is static: the jet's effect on
// it is the ground effect above.
struct DownwashConfig {
  bool enabled = false;
  int rotor_count = 4;
  double rotor_radius_m = 0.165;
  double drag_coefficient = 1.05;
  double core_length_m = 0.3;
  double spread = 0.1;
};

// The magnet of the gripper (§6.5.3.2): it holds the mating plate with a finite force. Each step
// the whole wrench the gripper applies to the carried package (force F, moment M about the plate
// centre) is read back: the plate's face carries compression, the magnet resists the rest, and
// the plate comes off when its demand, the pull max(0, F·n) along the plate normal n plus the
// prying moment |M − (M·n) n| over half the plate edge plus the shear |F − (F·n) n| over the
// friction coefficient, exceeds the holding force. Both engines compute that wrench: Bullet as
// the grip constraint's feedback (no face contact beside it: the forearm-package pair does not
// collide while attached, and the attach drops the pair's contact manifold), analytic free flight
// as the package's Newton-Euler wrench m(a − g), I ω̇ + ω × I ω; in a steady hover it is the
// package's weight and its moment (tests/world/magnet_load_test.cc). Four 10 × 3 mm N42 disc pairs
// of alternating polarity, ≈ 8 N each at contact (K&J Magnetics D62 data, magnet to magnet),
// derated to 24 N for the gap of the plate's cover: an assumption, the thesis gives no figure.
struct MagnetConfig {
  bool enabled = false;
  double holding_force_n = 24.0;
  double shear_friction = 0.4;  // steel-on-plastic-cover static friction, order of magnitude
};

// The packages' initial poses vary per seed: uniform in ±position_jitter_m (world x, y) and
// ±yaw_jitter_rad about z around the pose the world file gives. The author keeps the ranges small
// enough that packages neither overlap nor leave the table.
struct PackagePlacementConfig {
  bool enabled = false;
  Eigen::Vector2d position_jitter_m{0.03, 0.03};
  double yaw_jitter_rad = 0.15;
};

// Dryden turbulence (MIL-HDBK-1797 form, first-order longitudinal filter used on every axis):
// a Gauss-Markov wind with standard deviation sigma_mps per world axis and correlation time
// L / V, V the airspeed (at least min_airspeed_mps: indoors the vehicle hovers, and the eddies of
// the room's ventilation and the rotors' own recirculation set the time scale). The spec's
// intensities are for flight above 10 ft outdoors; indoors the values are an assumption: 0.15 m/s
// horizontally, 0.1 m/s vertically, L = 1.5 m (the scale of the room and the rotor wake).
struct TurbulenceConfig {
  bool enabled = false;
  Eigen::Vector3d sigma_mps{0.15, 0.15, 0.1};
  double length_scale_m = 1.5;
  double min_airspeed_mps = 0.5;
};

// Motion capture beyond white noise (§6.5.2): samples arrive latency_s after they were taken,
// plus Gaussian jitter, stamped when they arrive (as a ROS driver stamps them), so the consumer
// sees old poses as new. NaturalPoint quotes ≈ 5 ms camera-to-Motive latency for Prime cameras;
// with the network and the ROS bridge 8 ms, jitter 2 ms. Dropout bursts as MotionCaptureConfig.
struct MotionCaptureImperfections {
  bool enabled = false;
  double latency_s = 0.008;
  double jitter_s = 0.002;
  double dropout_start_probability = 0.002;  // per sample
};

// The autopilot's attitude estimate is off by a constant bias per trial (roll, pitch), drawn
// N(0, σ²): §6.4.2 measures ≈ 0.5° between the IMU's angles and those of its fused acceleration,
// which (6.10)–(6.11) estimate. σ = 0.5° = 0.0087 rad.
struct AttitudeBiasConfig {
  bool enabled = false;
  double sigma_rad = 0.0087;
};

// Motor lag and the autopilot's own loop: the rotors reach a commanded thrust and the torques
// the attitude loop asks for through a first-order lag (rotor speed dynamics of 13-inch
// propellers: tens of ms; 40 ms assumed), which the MPC's closed-loop model (4.1) does not have.
struct MotorLagConfig {
  bool enabled = false;
  double time_constant_s = 0.04;
};

// Battery sag under load: the pack's voltage drops by I R_int, I the current the rotors draw
// (∝ thrust^1.5, momentum theory), and rotor thrust at a fixed throttle ∝ V², so the thrust gain
// of (6.7) falls whenever the throttle rises. DJI TB47D: 22.2 V, 6S; ≈ 300 W at hover
// (99.9 Wh over the ≈ 20 min hover with payload) so ≈ 13.5 A at hover; R_int ≈ 30 mΩ for a 6S
// 4500 mAh LiPo pack (5 mΩ per cell, an assumption).
struct BatterySagConfig {
  bool enabled = false;
  double internal_resistance_ohm = 0.03;
  double nominal_voltage_v = 22.2;
  double hover_current_a = 13.5;
};

// The onboard camera (PointGrey Flea3 FL3-U3-13E4C: 1280 × 1024 px) as a pinhole: f from the
// robot's horizontal field of view, the marker's corners projected with Gaussian pixel noise
// (0.3 px, sub-pixel corner refinement), detected only when its perimeter is at least
// min_perimeter_rate of the larger image side (OpenCV aruco's minMarkerPerimeterRate default,
// 0.03) and it faces the camera within the robot's view angle, the pose solved from the four
// corners (planar PnP, hw/sim/planar_pnp.h) and delivered latency_s later (exposure, USB3 and
// marker detection on the NUC: ≈ 50 ms, an assumption).
struct CameraImperfections {
  bool enabled = false;
  int width_px = 1280;
  int height_px = 1024;
  double pixel_noise_px = 0.3;
  double min_perimeter_rate = 0.03;
  double latency_s = 0.05;
};

struct PlantDescription {
  RotorDragConfig rotor_drag;
  BodyDragConfig body_drag;
  GroundEffectConfig ground_effect;
  DownwashConfig downwash;
  MagnetConfig magnet;
  PackagePlacementConfig package_placement;
  TurbulenceConfig turbulence;
  MotionCaptureImperfections motion_capture;
  AttitudeBiasConfig attitude_bias;
  MotorLagConfig motor_lag;
  BatterySagConfig battery_sag;
  CameraImperfections camera;

  // Every effect enabled with its default values (tests and benchmarks of the full plant).
  static PlantDescription AllEnabled();
};

}  // namespace sortie::world
