// The MPC problems of issue 10 as tests/bench/controllers_mpc_bench.cc sets them up, shared by the
// Ipopt peer benchmark and its agreement test: the quadrotor (4.1) at N = 100, h = 0.02 s with the
// weights and limits of MpcQuadrotorController::MakeMpcConfig, and the aerial manipulator
// (5.3)-(5.8) at N = 75. Both warm-start from the reference controls 1 s into a 2 m rest-to-rest
// move, from x0 = the reference state displaced by (-0.1, 0.05, 0.05) m (the arm at zero).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_aerial_manipulator_model.h"
#include "controllers/mpc_tracking_cost.h"

namespace sortie::peer {

struct MpcPeerProblem {
  std::string name;
  std::unique_ptr<controllers::DdpDynamics> dynamics;
  std::unique_ptr<controllers::MpcTrackingCost> cost;
  int horizon = 0;
  controllers::DdpConfig solver;  // the control box and the MPC's solver settings
  Eigen::VectorXd x0;
  std::vector<Eigen::VectorXd> warm_start;  // N controls
};

MpcPeerProblem MakeQuadrotorProblem();
// `parameters` defaults to MpcAerialManipulatorParameters{} (joint rates clamped at 0.7 rad/s).
MpcPeerProblem MakeAerialManipulatorProblem(
    const controllers::MpcAerialManipulatorParameters& parameters = {});

// DDP (or Stagewise Newton) from the problem's warm start with a fresh regularisation schedule and
// `max_iterations` iterations at `relative_tolerance`.
struct DdpRun {
  controllers::DdpResult result;
  std::vector<Eigen::VectorXd> states;
  std::vector<Eigen::VectorXd> controls;
};
DdpRun SolveWithDdp(const MpcPeerProblem& problem, bool stagewise_newton, int max_iterations,
                    double relative_tolerance = 1e-9);

// The smallest iteration budget whose DDP cost is <= target (-1 if none up to max_iterations).
int DdpIterationsToReach(const MpcPeerProblem& problem, bool stagewise_newton, double target,
                         int max_iterations = 200);

}  // namespace sortie::peer
