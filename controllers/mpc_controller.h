// Receding-horizon tracking by DDP / Stagewise Newton (Algorithm 1, §4.1.3.3, §6.3.2): at every
// control tick the tracking cost (3.12)-(3.13) is sampled from the reference over the horizon, the
// previous solution is shifted forward as the warm start, DDP / Stagewise Newton iterates until
// the solver's convergence test holds or the budget solver.max_iterations is spent (DdpConfig),
// and the first control of the plan is returned.
//
// Model-agnostic: states, controls and the reference are the model's vectors. The quadrotor's
// roll-pitch-yaw-rate-thrust interface on top of this is MpcQuadrotorController.
//
// Failure handling (never a NaN out, nothing thrown): a non-finite state or reference, or a solve
// that diverges (non-finite or exploding predictions, no descent direction), makes the solution
// critical. The control is then the last feasible plan replayed open loop for up to `hold_time`,
// as the thesis does between slow NMPC updates (§4.1.4.4), and after that the hover control. A
// failure also drops the warm start so the next tick starts from the reference's controls.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_tracking_cost.h"
#include "controllers/types.h"

namespace sortie::controllers {

struct MpcControllerConfig {
  int horizon = 100;        // N stages
  double time_step = 0.02;  // h, s; must equal the model's
  DdpConfig solver;         // solver.max_iterations is the budget per tick
  MpcTrackingWeights weights;
  std::vector<int> angle_indices;    // state entries wrapped in the cost (yaw)
  double max_state_magnitude = 1e4;  // a predicted |x_i| above this counts as diverged
  double hold_time = 0.5;            // s the last feasible plan is replayed after a failure
};

struct MpcSolution {
  Eigen::VectorXd control;          // u to apply now; always finite
  Eigen::VectorXd predicted_state;  // x_1 the model predicts after `control`; finite unless hover
  DdpResult solver;                 // status and cost history of this tick's solve
  bool critical = false;
  CriticalReason reason = CriticalReason::kNone;
  bool held_plan = false;  // control replayed from the last feasible plan
  bool hover = false;      // control is the hover control (no feasible plan to replay)
};

class MpcController {
 public:
  // `model` must outlive the controller; its dimensions size everything. `hover_control` is the
  // safe control of last resort (finite, control_dim entries).
  MpcController(const DdpDynamics& model, MpcControllerConfig config,
                Eigen::VectorXd hover_control);

  // time: s on the reference's clock, increasing between calls; the warm start is shifted by
  // round(Δtime / h) stages.
  MpcSolution Compute(double time, const Eigen::VectorXd& state,
                      const MpcStageReference& reference);

  // Forgets the warm start and the held plan.
  void Reset();

  void set_hover_control(const Eigen::VectorXd& hover_control);
  const DdpSolver& solver() const { return solver_; }
  const MpcTrackingCost& cost() const { return cost_; }
  MpcTrackingCost& mutable_cost() { return cost_; }
  const MpcControllerConfig& config() const { return config_; }

 private:
  MpcSolution Fallback(double time, const Eigen::VectorXd& state, CriticalReason reason,
                       const DdpResult& result);
  bool PlanIsSane() const;

  const DdpDynamics* model_;
  MpcControllerConfig config_;
  Eigen::VectorXd hover_control_;
  DdpSolver solver_;
  MpcTrackingCost cost_;
  bool warm_ = false;
  double last_time_ = 0.0;
  // The last feasible plan, for the fallback.
  bool has_plan_ = false;
  double plan_time_ = 0.0;
  std::vector<Eigen::VectorXd> plan_states_;
  std::vector<Eigen::VectorXd> plan_controls_;
};

}  // namespace sortie::controllers
