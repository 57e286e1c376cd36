#include "tests/peer/ipopt_multiple_shooting.h"

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpJournalist.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <utility>

namespace sortie::peer {
namespace {

using controllers::DdpCost;
using controllers::DdpDynamics;
using Ipopt::Index;
using Ipopt::Number;

// Ipopt treats bounds beyond +-1e19 (nlp_lower/upper_bound_inf) as absent.
constexpr double kIpoptInfinity = 2e19;
constexpr int kProbesPerStage = 2;  // random perturbations per warm-start stage
constexpr unsigned kProbeSeed = 20240610u;

void CheckOrDie(bool condition, const char* message) {
  if (!condition) {
    std::fprintf(stderr, "SolveMultipleShooting: %s\n", message);
    std::abort();
  }
}

using Mask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;
using Pattern = std::vector<std::pair<int, int>>;  // (row, col) within one block

Pattern PatternOf(const Mask& mask, bool lower_triangle) {
  Pattern pattern;
  for (int r = 0; r < mask.rows(); ++r) {
    for (int c = 0; c < mask.cols(); ++c) {
      if (mask(r, c) && (!lower_triangle || r >= c)) pattern.emplace_back(r, c);
    }
  }
  return pattern;
}

// 1 outside the pattern, 0 inside: max |entry * outside| is the largest dropped derivative.
Eigen::ArrayXXd Outside(const Mask& mask) { return (!mask).cast<double>(); }

class MultipleShootingNlp : public Ipopt::TNLP {
 public:
  MultipleShootingNlp(const DdpDynamics& dynamics, const DdpCost& cost,
                      const Eigen::VectorXd& control_lower, const Eigen::VectorXd& control_upper,
                      const Eigen::VectorXd& x_init, const std::vector<Eigen::VectorXd>& controls,
                      const IpoptMultipleShootingOptions& options)
      : dynamics_(dynamics),
        cost_(cost),
        options_(options),
        n_(dynamics.StateDim()),
        m_(dynamics.ControlDim()),
        horizon_(static_cast<int>(controls.size())),
        x_init_(x_init),
        lower_(control_lower.size() == 0
                   ? Eigen::VectorXd::Constant(m_, -std::numeric_limits<double>::infinity())
                   : control_lower),
        upper_(control_upper.size() == 0
                   ? Eigen::VectorXd::Constant(m_, std::numeric_limits<double>::infinity())
                   : control_upper) {
    CheckOrDie(horizon_ > 0, "the warm start needs at least one control");
    CheckOrDie(x_init.size() == n_, "x_init has the wrong size");
    CheckOrDie(lower_.size() == m_ && upper_.size() == m_,
               "control limits need control_dim entries");
    xs_.assign(horizon_ + 1, Eigen::VectorXd::Zero(n_));
    us_.assign(horizon_, Eigen::VectorXd::Zero(m_));
    next_.setZero(n_);
    lambda_.setZero(n_);
    lx_.setZero(n_);
    lu_.setZero(m_);
    a_.setZero(n_, n_);
    b_.setZero(n_, m_);
    lxx_.setZero(n_, n_);
    luu_.setZero(m_, m_);
    lux_.setZero(m_, n_);
    fxx_.setZero(n_, n_);
    fux_.setZero(m_, n_);
    fuu_.setZero(m_, m_);

    // Warm start: the clamped controls rolled out from x_init.
    xs_[0] = x_init_;
    for (int k = 0; k < horizon_; ++k) {
      CheckOrDie(controls[k].size() == m_, "warm-start control has the wrong size");
      us_[k] = controls[k].cwiseMax(lower_).cwiseMin(upper_);
      dynamics_.Step(xs_[k], us_[k], &xs_[k + 1]);
    }
    initial_states_ = xs_;
    initial_controls_ = us_;
    ProbeSparsity();
    result_.exact_hessian = exact_hessian_;
  }

  bool exact_hessian() const { return exact_hessian_; }
  IpoptMultipleShootingResult& result() { return result_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_ * (horizon_ + 1) + m_ * horizon_;
    m = n_ * (horizon_ + 1);
    nnz_jac_g = n_ + horizon_ * (n_ + static_cast<int>(a_pattern_.size() + b_pattern_.size()));
    nnz_h_lag = horizon_ * static_cast<int>(hxx_pattern_.size() + hux_pattern_.size() +
                                            huu_pattern_.size()) +
                static_cast<int>(terminal_pattern_.size());
    index_style = C_STYLE;
    result_.jacobian_nonzeros = nnz_jac_g;
    result_.hessian_nonzeros = exact_hessian_ ? nnz_h_lag : 0;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    std::fill(x_l, x_l + n, -kIpoptInfinity);
    std::fill(x_u, x_u + n, kIpoptInfinity);
    for (int k = 0; k < horizon_; ++k) {
      for (int i = 0; i < m_; ++i) {
        const int index = ControlIndex(k) + i;
        if (std::isfinite(lower_(i))) x_l[index] = lower_(i);
        if (std::isfinite(upper_(i))) x_u[index] = upper_(i);
      }
    }
    std::fill(g_l, g_l + m, 0.0);
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool init_z, Number* /*z_L*/,
                          Number* /*z_U*/, Index /*m*/, bool init_lambda,
                          Number* /*lambda*/) override {
    if (!init_x || init_z || init_lambda) return false;
    for (int k = 0; k <= horizon_; ++k) {
      Eigen::Map<Eigen::VectorXd>(x + StateIndex(k), n_) = initial_states_[k];
    }
    for (int k = 0; k < horizon_; ++k) {
      Eigen::Map<Eigen::VectorXd>(x + ControlIndex(k), m_) = initial_controls_[k];
    }
    return true;
  }

  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& obj_value) override {
    Unpack(x);
    obj_value = Cost();
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index /*n*/, const Number* x, bool /*new_x*/, Number* grad_f) override {
    Unpack(x);
    for (int k = 0; k < horizon_; ++k) {
      cost_.StageDerivatives(k, xs_[k], us_[k], &lx_, &lu_, &lxx_, &luu_, &lux_);
      Eigen::Map<Eigen::VectorXd>(grad_f + StateIndex(k), n_) = lx_;
      Eigen::Map<Eigen::VectorXd>(grad_f + ControlIndex(k), m_) = lu_;
    }
    cost_.TerminalDerivatives(xs_[horizon_], &lx_, &lxx_);
    Eigen::Map<Eigen::VectorXd>(grad_f + StateIndex(horizon_), n_) = lx_;
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Number* g) override {
    Unpack(x);
    Eigen::Map<Eigen::VectorXd>(g, n_) = xs_[0] - x_init_;
    for (int k = 0; k < horizon_; ++k) {
      dynamics_.Step(xs_[k], us_[k], &next_);
      Eigen::Map<Eigen::VectorXd>(g + n_ * (k + 1), n_) = xs_[k + 1] - next_;
    }
    return next_.allFinite();
  }

  bool eval_jac_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Index nele_jac,
                  Index* i_row, Index* j_col, Number* values) override {
    int e = 0;
    if (values == nullptr) {
      for (int i = 0; i < n_; ++i, ++e) {
        i_row[e] = i;
        j_col[e] = StateIndex(0) + i;
      }
      for (int k = 0; k < horizon_; ++k) {
        const int row = n_ * (k + 1);
        for (int i = 0; i < n_; ++i, ++e) {
          i_row[e] = row + i;
          j_col[e] = StateIndex(k + 1) + i;
        }
        for (const auto& [r, c] : a_pattern_) {
          i_row[e] = row + r;
          j_col[e++] = StateIndex(k) + c;
        }
        for (const auto& [r, c] : b_pattern_) {
          i_row[e] = row + r;
          j_col[e++] = ControlIndex(k) + c;
        }
      }
      return e == nele_jac;
    }
    Unpack(x);
    for (int i = 0; i < n_; ++i) values[e++] = 1.0;
    for (int k = 0; k < horizon_; ++k) {
      dynamics_.Linearize(xs_[k], us_[k], &a_, &b_);
      for (int i = 0; i < n_; ++i) values[e++] = 1.0;
      for (const auto& [r, c] : a_pattern_) values[e++] = -a_(r, c);
      for (const auto& [r, c] : b_pattern_) values[e++] = -b_(r, c);
      if (options_.probe_sparsity) {
        Drop((a_.array().abs() * a_outside_).maxCoeff());
        Drop((b_.array().abs() * b_outside_).maxCoeff());
      }
    }
    return e == nele_jac && a_.allFinite() && b_.allFinite();
  }

  // Lower triangle of sigma * Hessian(J) + sum_k lambda_{k+1}' Hessian(x_{k+1} - f(x_k, u_k)):
  // the dynamics curvature enters with weights -lambda_{k+1}.
  bool eval_h(Index /*n*/, const Number* x, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* lambda, bool /*new_lambda*/, Index nele_hess, Index* i_row,
              Index* j_col, Number* values) override {
    if (!exact_hessian_) return false;
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < horizon_; ++k) {
        for (const auto& [r, c] : hxx_pattern_) {
          i_row[e] = StateIndex(k) + r;
          j_col[e++] = StateIndex(k) + c;
        }
        for (const auto& [r, c] : hux_pattern_) {
          i_row[e] = ControlIndex(k) + r;
          j_col[e++] = StateIndex(k) + c;
        }
        for (const auto& [r, c] : huu_pattern_) {
          i_row[e] = ControlIndex(k) + r;
          j_col[e++] = ControlIndex(k) + c;
        }
      }
      for (const auto& [r, c] : terminal_pattern_) {
        i_row[e] = StateIndex(horizon_) + r;
        j_col[e++] = StateIndex(horizon_) + c;
      }
      return e == nele_hess;
    }
    Unpack(x);
    for (int k = 0; k < horizon_; ++k) {
      cost_.StageDerivatives(k, xs_[k], us_[k], &lx_, &lu_, &lxx_, &luu_, &lux_);
      lxx_ *= obj_factor;
      luu_ *= obj_factor;
      lux_ *= obj_factor;
      lambda_ = -Eigen::Map<const Eigen::VectorXd>(lambda + n_ * (k + 1), n_);
      if (!dynamics_.SecondOrderTerms(xs_[k], us_[k], lambda_, &fxx_, &fux_, &fuu_)) return false;
      lxx_ += fxx_;
      luu_ += fuu_;
      lux_ += fux_;
      for (const auto& [r, c] : hxx_pattern_) values[e++] = 0.5 * (lxx_(r, c) + lxx_(c, r));
      for (const auto& [r, c] : hux_pattern_) values[e++] = lux_(r, c);
      for (const auto& [r, c] : huu_pattern_) values[e++] = 0.5 * (luu_(r, c) + luu_(c, r));
      if (options_.probe_sparsity) {
        Drop((lxx_.array().abs() * hxx_outside_).maxCoeff());
        Drop((lux_.array().abs() * hux_outside_).maxCoeff());
        Drop((luu_.array().abs() * huu_outside_).maxCoeff());
      }
    }
    cost_.TerminalDerivatives(xs_[horizon_], &lx_, &lxx_);
    lxx_ *= obj_factor;
    for (const auto& [r, c] : terminal_pattern_) values[e++] = 0.5 * (lxx_(r, c) + lxx_(c, r));
    if (options_.probe_sparsity) Drop((lxx_.array().abs() * terminal_outside_).maxCoeff());
    return e == nele_hess;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index /*n*/, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number /*obj_value*/,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    Unpack(x);
    result_.states = xs_;
    result_.controls = us_;
    result_.cost = Cost();
    double dynamics_violation = 0.0;
    for (int k = 0; k < horizon_; ++k) {
      dynamics_.Step(xs_[k], us_[k], &next_);
      dynamics_violation = std::max(dynamics_violation, (xs_[k + 1] - next_).cwiseAbs().maxCoeff());
    }
    double bound_violation = 0.0;
    for (const Eigen::VectorXd& u : us_) {
      bound_violation =
          std::max({bound_violation, (lower_ - u).maxCoeff(), (u - upper_).maxCoeff()});
    }
    result_.dynamics_violation = dynamics_violation;
    result_.constraint_violation =
        std::max({dynamics_violation, (xs_[0] - x_init_).cwiseAbs().maxCoeff(), bound_violation});
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value,
                             Number /*inf_pr*/, Number /*inf_du*/, Number /*mu*/, Number /*d_norm*/,
                             Number /*regularization_size*/, Number /*alpha_du*/,
                             Number /*alpha_pr*/, Index /*ls_trials*/,
                             const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    result_.iterations = iter;
    if (mode != Ipopt::RegularMode || !(obj_value <= options_.stop_objective)) return true;
    if (ip_cq->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX) > options_.stop_violation) {
      return true;
    }
    result_.stopped_at_target = true;
    return false;
  }

 private:
  int StateIndex(int k) const { return n_ * k; }
  int ControlIndex(int k) const { return n_ * (horizon_ + 1) + m_ * k; }

  void Unpack(const Number* z) {
    for (int k = 0; k <= horizon_; ++k) {
      xs_[k] = Eigen::Map<const Eigen::VectorXd>(z + StateIndex(k), n_);
    }
    for (int k = 0; k < horizon_; ++k) {
      us_[k] = Eigen::Map<const Eigen::VectorXd>(z + ControlIndex(k), m_);
    }
  }

  double Cost() const {
    double total = 0.0;
    for (int k = 0; k < horizon_; ++k) total += cost_.StageCost(k, xs_[k], us_[k]);
    return total + cost_.TerminalCost(xs_[horizon_]);
  }

  void Drop(double magnitude) {
    result_.dropped_derivative = std::max(result_.dropped_derivative, magnitude);
  }

  // The union of the non-zeros of A, B and the stage Hessians over the warm start and seeded random
  // perturbations of it (states by +-0.2 (1 + |x|), controls by +-0.2 (1 + |u|) within the box,
  // multipliers in [-1, 1]).
  void ProbeSparsity() {
    Mask a_mask = Mask::Constant(n_, n_, !options_.probe_sparsity);
    Mask b_mask = Mask::Constant(n_, m_, !options_.probe_sparsity);
    Mask hxx_mask = Mask::Constant(n_, n_, !options_.probe_sparsity);
    Mask hux_mask = Mask::Constant(m_, n_, !options_.probe_sparsity);
    Mask huu_mask = Mask::Constant(m_, m_, !options_.probe_sparsity);
    Mask terminal_mask = Mask::Constant(n_, n_, !options_.probe_sparsity);
    exact_hessian_ = options_.exact_hessian;

    std::mt19937 generator(kProbeSeed);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    const auto perturb = [&](const Eigen::VectorXd& v) {
      Eigen::VectorXd out = v;
      for (Eigen::Index i = 0; i < v.size(); ++i)
        out(i) += 0.2 * (1.0 + std::abs(v(i))) * uniform(generator);
      return out;
    };
    Eigen::VectorXd lambda(n_);
    for (int k = 0; k <= horizon_; ++k) {
      for (int probe = 0; probe <= kProbesPerStage; ++probe) {
        const Eigen::VectorXd x = probe == 0 ? initial_states_[k] : perturb(initial_states_[k]);
        if (k == horizon_) {
          cost_.TerminalDerivatives(x, &lx_, &lxx_);
          terminal_mask = terminal_mask || (lxx_.array() != 0.0);
          continue;
        }
        const Eigen::VectorXd u =
            (probe == 0 ? initial_controls_[k] : perturb(initial_controls_[k]))
                .cwiseMax(lower_)
                .cwiseMin(upper_);
        dynamics_.Linearize(x, u, &a_, &b_);
        a_mask = a_mask || (a_.array() != 0.0);
        b_mask = b_mask || (b_.array() != 0.0);
        cost_.StageDerivatives(k, x, u, &lx_, &lu_, &lxx_, &luu_, &lux_);
        hxx_mask = hxx_mask || (lxx_.array() != 0.0);
        hux_mask = hux_mask || (lux_.array() != 0.0);
        huu_mask = huu_mask || (luu_.array() != 0.0);
        if (exact_hessian_) {
          for (int i = 0; i < n_; ++i) lambda(i) = uniform(generator);
          if (dynamics_.SecondOrderTerms(x, u, lambda, &fxx_, &fux_, &fuu_)) {
            hxx_mask = hxx_mask || (fxx_.array() != 0.0);
            hux_mask = hux_mask || (fux_.array() != 0.0);
            huu_mask = huu_mask || (fuu_.array() != 0.0);
          } else {
            exact_hessian_ = false;  // the model has no curvature: quasi-Newton
          }
        }
      }
    }
    // Symmetric blocks: both triangles, and the diagonal for Ipopt's regularisation.
    hxx_mask = hxx_mask || hxx_mask.transpose();
    huu_mask = huu_mask || huu_mask.transpose();
    terminal_mask = terminal_mask || terminal_mask.transpose();
    hxx_mask.matrix().diagonal().setConstant(true);
    huu_mask.matrix().diagonal().setConstant(true);
    terminal_mask.matrix().diagonal().setConstant(true);

    a_pattern_ = PatternOf(a_mask, false);
    b_pattern_ = PatternOf(b_mask, false);
    hxx_pattern_ = PatternOf(hxx_mask, true);
    hux_pattern_ = PatternOf(hux_mask, false);
    huu_pattern_ = PatternOf(huu_mask, true);
    terminal_pattern_ = PatternOf(terminal_mask, true);
    a_outside_ = Outside(a_mask);
    b_outside_ = Outside(b_mask);
    hxx_outside_ = Outside(hxx_mask);
    hux_outside_ = Outside(hux_mask);
    huu_outside_ = Outside(huu_mask);
    terminal_outside_ = Outside(terminal_mask);
  }

  const DdpDynamics& dynamics_;
  const DdpCost& cost_;
  IpoptMultipleShootingOptions options_;
  int n_;
  int m_;
  int horizon_;
  Eigen::VectorXd x_init_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
  bool exact_hessian_ = false;

  std::vector<Eigen::VectorXd> initial_states_;
  std::vector<Eigen::VectorXd> initial_controls_;
  Pattern a_pattern_, b_pattern_, hxx_pattern_, hux_pattern_, huu_pattern_, terminal_pattern_;
  Eigen::ArrayXXd a_outside_, b_outside_, hxx_outside_, hux_outside_, huu_outside_,
      terminal_outside_;

  // Workspace.
  std::vector<Eigen::VectorXd> xs_;
  std::vector<Eigen::VectorXd> us_;
  Eigen::VectorXd next_, lambda_, lx_, lu_;
  Eigen::MatrixXd a_, b_, lxx_, luu_, lux_, fxx_, fux_, fuu_;

  IpoptMultipleShootingResult result_;
};

// Collects what Ipopt prints (the derivative checker's report).
class StringJournal : public Ipopt::Journal {
 public:
  explicit StringJournal(Ipopt::EJournalLevel level) : Ipopt::Journal("sortie_string", level) {}
  const std::string& text() const { return text_; }

 protected:
  void PrintImpl(Ipopt::EJournalCategory /*category*/, Ipopt::EJournalLevel /*level*/,
                 const char* str) override {
    text_ += str;
  }
  void PrintfImpl(Ipopt::EJournalCategory /*category*/, Ipopt::EJournalLevel /*level*/,
                  const char* format, va_list arguments) override {
    char buffer[1024];
    std::vsnprintf(buffer, sizeof(buffer), format, arguments);
    text_ += buffer;
  }
  void FlushBufferImpl() override {}

 private:
  std::string text_;
};

}  // namespace

struct IpoptMultipleShootingSolver::Application {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> ipopt;
  bool initialized = false;
};

IpoptMultipleShootingSolver::IpoptMultipleShootingSolver(IpoptMultipleShootingOptions options)
    : options_(options), application_(std::make_unique<Application>()) {
  application_->ipopt = IpoptApplicationFactory();
  Ipopt::OptionsList& ipopt_options = *application_->ipopt->Options();
  ipopt_options.SetIntegerValue("print_level", options_.print_level);
  ipopt_options.SetStringValue("sb", "yes");  // no banner
  if (options_.print_level >= 5) ipopt_options.SetStringValue("print_timing_statistics", "yes");
  application_->initialized =
      application_->ipopt->Initialize(std::string()) == Ipopt::Solve_Succeeded;  // no ipopt.opt
}

IpoptMultipleShootingSolver::~IpoptMultipleShootingSolver() = default;

IpoptMultipleShootingResult IpoptMultipleShootingSolver::Solve(
    const DdpDynamics& dynamics, const DdpCost& cost, const Eigen::VectorXd& control_lower,
    const Eigen::VectorXd& control_upper, const Eigen::VectorXd& x_init,
    const std::vector<Eigen::VectorXd>& controls) {
  // Ipopt's SmartPtr owns the NLP; the result is copied out before it goes.
  Ipopt::SmartPtr<MultipleShootingNlp> nlp = new MultipleShootingNlp(
      dynamics, cost, control_lower, control_upper, x_init, controls, options_);
  if (!application_->initialized) {
    IpoptMultipleShootingResult result = nlp->result();
    result.ipopt_status = static_cast<int>(Ipopt::Invalid_Option);
    return result;
  }
  Ipopt::OptionsList& ipopt_options = *application_->ipopt->Options();
  ipopt_options.SetNumericValue("tol", options_.tolerance);
  ipopt_options.SetIntegerValue("max_iter", options_.max_iterations);
  ipopt_options.SetStringValue("mu_strategy", options_.mu_strategy);
  ipopt_options.SetStringValue("hessian_approximation",
                               nlp->exact_hessian() ? "exact" : "limited-memory");
  const Ipopt::ApplicationReturnStatus status =
      application_->ipopt->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
  IpoptMultipleShootingResult result = nlp->result();
  result.ipopt_status = static_cast<int>(status);
  result.succeeded = status == Ipopt::Solve_Succeeded ||
                     status == Ipopt::Solved_To_Acceptable_Level ||
                     (status == Ipopt::User_Requested_Stop && result.stopped_at_target);
  return result;
}

IpoptMultipleShootingResult SolveMultipleShooting(const DdpDynamics& dynamics, const DdpCost& cost,
                                                  const Eigen::VectorXd& control_lower,
                                                  const Eigen::VectorXd& control_upper,
                                                  const Eigen::VectorXd& x_init,
                                                  const std::vector<Eigen::VectorXd>& controls,
                                                  const IpoptMultipleShootingOptions& options) {
  IpoptMultipleShootingSolver solver(options);
  return solver.Solve(dynamics, cost, control_lower, control_upper, x_init, controls);
}

std::vector<std::string> CheckDerivatives(const DdpDynamics& dynamics, const DdpCost& cost,
                                          const Eigen::VectorXd& control_lower,
                                          const Eigen::VectorXd& control_upper,
                                          const Eigen::VectorXd& x_init,
                                          const std::vector<Eigen::VectorXd>& controls,
                                          double tolerance) {
  Ipopt::SmartPtr<MultipleShootingNlp> nlp =
      new MultipleShootingNlp(dynamics, cost, control_lower, control_upper, x_init, controls, {});
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& options = *app->Options();
  options.SetIntegerValue("print_level", 0);
  options.SetStringValue("sb", "yes");
  options.SetIntegerValue("max_iter", 0);
  options.SetStringValue("hessian_approximation",
                         nlp->exact_hessian() ? "exact" : "limited-memory");
  options.SetStringValue("derivative_test", nlp->exact_hessian() ? "second-order" : "first-order");
  options.SetNumericValue("derivative_test_tol", tolerance);
  options.SetNumericValue("point_perturbation_radius", 0.0);  // at the starting point itself
  Ipopt::SmartPtr<StringJournal> journal = new StringJournal(Ipopt::J_WARNING);
  app->Jnlst()->AddJournal(Ipopt::GetRawPtr(journal));
  std::vector<std::string> flagged;
  if (app->Initialize(std::string()) != Ipopt::Solve_Succeeded) {
    flagged.push_back("Ipopt did not initialise");
    return flagged;
  }
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
  std::istringstream lines(journal->text());
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty() && line[0] == '*') flagged.push_back(line);  // Ipopt marks errors with '*'
  }
  if (journal->text().find("Starting derivative checker") == std::string::npos) {
    flagged.push_back("the derivative checker did not run");
  }
  return flagged;
}

}  // namespace sortie::peer
