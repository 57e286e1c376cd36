// The motion-capture system (§6.5.2) as a sensor model: body pose samples at a fixed rate (100 Hz)
// with Gaussian noise, and dropouts that come in bursts (a two-state Markov chain per sample: a
// dropout starts with `dropout_start_probability` and each dropped sample ends it with
// 1 / mean_dropout_samples). A blocked system (the "lost while gripping" fault) delivers nothing.
//
// Noise: position N(0, σ_p² I) per axis (m); orientation a body-frame rotation exp([n]×) with
// n ~ N(0, σ_r² I) (rad); velocity N(0, σ_v² I) (m/s). Each due sample draws the same count of
// random numbers whatever happens to it, so a dropout or a fault does not shift later noise.
// Times in s on the caller's clock (sim time).
//
// Latency (plant.motion_capture): a sample taken at t arrives at t + latency_s + jitter (jitter
// ~ N(0, jitter_s²), at least 1 ms after the previous arrival) and is stamped with its arrival
// time, as a
// ROS driver stamps it: the consumer sees a pose latency_s old as current.
// Faults (set_fault): kDropout withholds samples; kFreeze keeps delivering the pose of the last
// sample before the fault with new stamps; kLag adds extra latency.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>

#include "hw/driver_status.h"
#include "hw/pose_source.h"
#include "hw/sim/random_stream.h"

namespace sortie::hw::sim {

struct MotionCaptureConfig {
  double rate_hz = 100.0;
  double position_noise_m = 0.001;
  double orientation_noise_rad = 0.002;
  double velocity_noise_mps = 0.01;
  double dropout_start_probability = 0.001;  // per sample
  double mean_dropout_samples = 5.0;         // mean burst length, samples (>= 1)
  // Sample age for kDegraded (missed a sample or two) and kNotResponding.
  double degraded_after_s = 0.025;
  double timeout_s = 0.1;
  double latency_s = 0.0;  // capture to arrival
  double jitter_s = 0.0;   // σ of the arrival time
};

enum class MotionCaptureFault { kNone, kDropout, kFreeze, kLag };

class MotionCaptureModel {
 public:
  MotionCaptureModel(MotionCaptureConfig config, std::uint64_t seed);

  // Called every simulation step with the true body state. When a sample is due (every
  // 1/rate_hz from t = 0) and neither dropped nor blocked, it becomes Latest() and is returned.
  std::optional<PoseMeasurement> Update(double time_s, const Eigen::Isometry3d& true_pose,
                                        const Eigen::Vector3d& true_velocity, bool blocked);

  const std::optional<PoseMeasurement>& Latest() const { return latest_; }
  // A sensor fault (`extra_latency_s` for kLag); kNone clears it. `blocked` in Update() is the
  // same as kDropout.
  void set_fault(MotionCaptureFault fault, double extra_latency_s = 0.0);
  // Samples the fault changed: withheld (dropout), frozen, or delayed (lag).
  std::uint64_t faulted_count() const { return faulted_count_; }
  DriverStatus Status(double now_s) const;
  const MotionCaptureConfig& config() const { return config_; }
  std::uint64_t due_count() const { return due_count_; }
  std::uint64_t dropped_count() const { return dropped_count_; }

 private:
  MotionCaptureConfig config_;
  RandomStream random_;
  std::uint64_t next_sample_index_ = 0;
  std::uint64_t due_count_ = 0;
  std::uint64_t dropped_count_ = 0;
  bool in_dropout_ = false;
  std::optional<PoseMeasurement> latest_;
  MotionCaptureFault fault_ = MotionCaptureFault::kNone;
  double extra_latency_s_ = 0.0;
  std::optional<PoseMeasurement> frozen_;
  std::uint64_t faulted_count_ = 0;
  std::deque<PoseMeasurement> in_flight_;  // stamped with their arrival time
  double last_arrival_s_ = 0.0;
};

}  // namespace sortie::hw::sim
