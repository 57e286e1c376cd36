#include "hw/sim/motion_capture_model.h"

#include <algorithm>
#include <cmath>

namespace sortie::hw::sim {

MotionCaptureModel::MotionCaptureModel(MotionCaptureConfig config, std::uint64_t seed)
    : config_(config), random_(seed, "motion_capture") {}

void MotionCaptureModel::set_fault(MotionCaptureFault fault, double extra_latency_s) {
  if (fault == MotionCaptureFault::kFreeze && fault_ != MotionCaptureFault::kFreeze) {
    frozen_ = latest_;
  }
  fault_ = fault;
  extra_latency_s_ = extra_latency_s;
}

std::optional<PoseMeasurement> MotionCaptureModel::Update(double time_s,
                                                          const Eigen::Isometry3d& true_pose,
                                                          const Eigen::Vector3d& true_velocity,
                                                          bool blocked) {
  const double period = 1.0 / config_.rate_hz;
  // A small slack so that a sample due at k/rate is taken at the step landing on it despite
  // rounding in the step count times the step.
  if (time_s + 1e-9 >= static_cast<double>(next_sample_index_) * period) {
    while (static_cast<double>(next_sample_index_) * period <= time_s + 1e-9) ++next_sample_index_;
    ++due_count_;

    Eigen::Vector3d position_noise, rotation_noise, velocity_noise;
    for (int i = 0; i < 3; ++i) position_noise[i] = random_.Normal(0.0, config_.position_noise_m);
    for (int i = 0; i < 3; ++i)
      rotation_noise[i] = random_.Normal(0.0, config_.orientation_noise_rad);
    for (int i = 0; i < 3; ++i) velocity_noise[i] = random_.Normal(0.0, config_.velocity_noise_mps);
    const double dropout_start_draw = random_.Uniform();
    const double dropout_end_draw = random_.Uniform();
    const double jitter = config_.jitter_s > 0.0 ? random_.Normal(0.0, config_.jitter_s) : 0.0;

    if (in_dropout_) {
      in_dropout_ = dropout_end_draw >= 1.0 / std::max(1.0, config_.mean_dropout_samples);
    } else {
      in_dropout_ = dropout_start_draw < config_.dropout_start_probability;
    }
    const bool withheld = blocked || fault_ == MotionCaptureFault::kDropout;
    if (in_dropout_ || withheld) {
      ++dropped_count_;
      if (withheld && !in_dropout_) ++faulted_count_;
    } else {
      PoseMeasurement sample;
      sample.pose = true_pose;
      sample.pose.translation() += position_noise;
      const double angle = rotation_noise.norm();
      if (angle > 0.0) {
        sample.pose.linear() = true_pose.linear() *
                               Eigen::AngleAxisd(angle, rotation_noise / angle).toRotationMatrix();
      }
      sample.velocity = true_velocity + velocity_noise;
      double latency = std::max(0.0, config_.latency_s + jitter);
      if (fault_ == MotionCaptureFault::kFreeze && frozen_) {
        sample.pose = frozen_->pose;
        sample.velocity = frozen_->velocity;
        ++faulted_count_;
      } else if (fault_ == MotionCaptureFault::kLag) {
        latency += extra_latency_s_;
        ++faulted_count_;
      }
      // Arrivals keep their order on the one network link, at least a millisecond apart (two
      // samples never share a stamp: a consumer differencing poses divides by the gap).
      sample.stamp_s = std::max(time_s + latency,
                                last_arrival_s_ + (latest_ || !in_flight_.empty() ? 1e-3 : 0.0));
      last_arrival_s_ = sample.stamp_s;
      in_flight_.push_back(sample);
    }
  }

  std::optional<PoseMeasurement> delivered;
  while (!in_flight_.empty() && in_flight_.front().stamp_s <= time_s + 1e-9) {
    PoseMeasurement sample = in_flight_.front();
    in_flight_.pop_front();
    sample.sequence = latest_ ? latest_->sequence + 1 : 0;
    latest_ = sample;
    delivered = sample;
  }
  return delivered;
}

DriverStatus MotionCaptureModel::Status(double now_s) const {
  DriverStatus status;
  if (!latest_) {
    status.health = DriverHealth::kNotResponding;
    status.reason = "no motion-capture sample yet";
    return status;
  }
  status.last_update_s = latest_->stamp_s;
  const double age = now_s - latest_->stamp_s;
  if (age > config_.timeout_s) {
    status.health = DriverHealth::kNotResponding;
    status.reason = "no motion-capture sample within timeout";
  } else if (age > config_.degraded_after_s) {
    status.health = DriverHealth::kDegraded;
    status.reason = "motion-capture samples dropped";
  }
  return status;
}

}  // namespace sortie::hw::sim
