#include "controllers/mpc_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "base/check.h"

namespace sortie::controllers {

MpcController::MpcController(const DdpDynamics& model, MpcControllerConfig config,
                             Eigen::VectorXd hover_control)
    : model_(&model),
      config_(std::move(config)),
      hover_control_(std::move(hover_control)),
      solver_(model.StateDim(), model.ControlDim(), config_.horizon, config_.solver),
      cost_(model.StateDim(), model.ControlDim(), config_.horizon, config_.weights,
            config_.angle_indices) {
  SORTIE_CHECK(hover_control_.size() == model.ControlDim() && hover_control_.allFinite() &&
                   config_.time_step > 0.0,
               "MpcController: hover control must be finite, time step positive");
}

void MpcController::Reset() {
  solver_.ResetRegularization();
  warm_ = false;
  has_plan_ = false;
}

void MpcController::set_hover_control(const Eigen::VectorXd& hover_control) {
  if (hover_control.size() == hover_control_.size() && hover_control.allFinite()) {
    hover_control_ = hover_control;
  }
}

bool MpcController::PlanIsSane() const {
  for (const Eigen::VectorXd& x : solver_.states()) {
    if (!x.allFinite() || x.cwiseAbs().maxCoeff() > config_.max_state_magnitude) return false;
  }
  for (const Eigen::VectorXd& u : solver_.controls()) {
    if (!u.allFinite()) return false;
  }
  return true;
}

MpcSolution MpcController::Fallback(double time, const Eigen::VectorXd& state,
                                    CriticalReason reason, const DdpResult& result) {
  MpcSolution solution;
  solution.critical = true;
  solution.reason = reason;
  solution.solver = result;
  solver_.ResetRegularization();
  warm_ = false;
  const double elapsed = time - plan_time_;
  if (has_plan_ && std::isfinite(elapsed) && elapsed >= 0.0 && elapsed <= config_.hold_time) {
    const int index = std::clamp(static_cast<int>(std::lround(elapsed / config_.time_step)), 0,
                                 config_.horizon - 1);
    solution.control = plan_controls_[index];
    solution.predicted_state = plan_states_[index + 1];
    solution.held_plan = true;
    return solution;
  }
  solution.control = hover_control_;
  solution.predicted_state = state.allFinite() ? state : Eigen::VectorXd::Zero(state.size());
  solution.hover = true;
  return solution;
}

MpcSolution MpcController::Compute(double time, const Eigen::VectorXd& state,
                                   const MpcStageReference& reference) {
  const int n = model_->StateDim();
  SORTIE_CHECK(state.size() == n, "MpcController: state has the wrong size");
  DdpResult invalid;
  invalid.status = DdpStatus::kInvalidInput;
  if (!state.allFinite() || !std::isfinite(time)) {
    return Fallback(time, state, CriticalReason::kNonFiniteInput, invalid);
  }
  if (!cost_.SampleReference(reference, time, config_.time_step)) {
    return Fallback(time, state, CriticalReason::kNonFiniteInput, invalid);
  }

  // Warm start (Algorithm 1): shift the previous plan, or start from the reference's controls.
  if (warm_ && time >= last_time_) {
    const int steps = static_cast<int>(std::lround((time - last_time_) / config_.time_step));
    solver_.ShiftControls(steps, cost_.desired_controls()[config_.horizon - 1]);
  } else {
    std::vector<Eigen::VectorXd> initial(cost_.desired_controls().begin(),
                                         cost_.desired_controls().begin() + config_.horizon);
    solver_.SetControls(initial);
  }

  const DdpResult result = solver_.Solve(*model_, cost_, state);
  if (result.status == DdpStatus::kDiverged || result.status == DdpStatus::kInvalidInput ||
      !PlanIsSane()) {
    return Fallback(time, state, CriticalReason::kDiverging, result);
  }

  warm_ = true;
  last_time_ = time;
  has_plan_ = true;
  plan_time_ = time;
  plan_states_ = solver_.states();
  plan_controls_ = solver_.controls();

  MpcSolution solution;
  solution.control = solver_.controls()[0];
  solution.predicted_state = solver_.states()[1];
  solution.solver = result;
  return solution;
}

}  // namespace sortie::controllers
