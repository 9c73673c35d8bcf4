#include "holdfast/gen/trim.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/QR>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlopt.hpp>

namespace holdfast::gen {
namespace {

std::vector<int> VelocityRows(const ModelAdapter& model) {
  std::vector<int> rows;
  for (int i = 0; i < model.num_states; ++i) {
    if (model.velocity_state[static_cast<size_t>(i)]) rows.push_back(i);
  }
  return rows;
}

struct TrimProblem {
  const ModelAdapter& model;
  const Eigen::VectorXd& x;
  std::vector<int> rows;
  Eigen::VectorXd zero_disturbance;

  // r(F) and J = ∂r/∂F, from the AD linearisation.
  void Evaluate(const Eigen::VectorXd& F, Eigen::VectorXd& r, Eigen::MatrixXd& J) const {
    const Linearization lin = model.linearize(x, F, zero_disturbance);
    r.resize(static_cast<int>(rows.size()));
    J.resize(static_cast<int>(rows.size()), model.num_inputs);
    for (size_t k = 0; k < rows.size(); ++k) {
      r(static_cast<int>(k)) = lin.affine(rows[k]);
      J.row(static_cast<int>(k)) = lin.input.row(rows[k]);
    }
  }
};

double LeastSquaresObjective(unsigned n, const double* F, double* grad, void* data) {
  const auto& p = *static_cast<const TrimProblem*>(data);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  p.Evaluate(Eigen::Map<const Eigen::VectorXd>(F, n), r, J);
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = J.transpose() * r;
  return 0.5 * r.squaredNorm();
}

double NormObjective(unsigned n, const double* F, double* grad, void*) {
  const Eigen::Map<const Eigen::VectorXd> v(F, n);
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = v;
  return 0.5 * v.squaredNorm();
}

void EquilibriumConstraint(unsigned m, double* result, unsigned n, const double* F, double* grad, void* data) {
  const auto& p = *static_cast<const TrimProblem*>(data);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  p.Evaluate(Eigen::Map<const Eigen::VectorXd>(F, n), r, J);
  Eigen::Map<Eigen::VectorXd>(result, m) = r;
  if (grad) {
    // NLopt wants grad[i*n + j] = ∂c_i/∂F_j (row-major).
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) = J;
  }
}

/// Runs an NLopt optimisation; a round-off stop keeps the point reached (NLopt has already
/// written it into x). Other failures are rethrown with the stage named.
void RunNlopt(nlopt::opt& opt, std::vector<double>& x, const char* stage) {
  double value = 0.0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    // Converged to round-off: x holds the last iterate.
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("FindTrim(): NLopt {} stage failed ({}: {}). Fix: check the operating point and "
                                         "the input bounds in the spec",
                                         stage, opt.get_algorithm_name(), e.what()));
  }
}

}  // namespace

Trim FindTrim(const ModelAdapter& model, const Eigen::VectorXd& operating_state, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper) {
  const int nu = model.num_inputs;
  TrimProblem problem{model, operating_state, VelocityRows(model), Eigen::VectorXd::Zero(model.num_disturbances)};
  const unsigned m = static_cast<unsigned>(problem.rows.size());
  const std::vector<double> lo(lower.data(), lower.data() + nu), hi(upper.data(), upper.data() + nu);

  {
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    problem.Evaluate(lower.cwiseMax(0.0).cwiseMin(upper), r, J);
    if (!r.allFinite() || !J.allFinite()) {
      throw std::invalid_argument(fmt::format("FindTrim(): the model {} returns non-finite derivatives at the operating "
                                              "point. Fix: move [operating_point].state away from the model's "
                                              "singularities (e.g. |theta| = pi/2)",
                                              model.name));
    }
  }

  // Stage 1: bounded least squares, to decide whether an equilibrium exists within the bounds.
  std::vector<double> F(static_cast<size_t>(nu));
  for (int i = 0; i < nu; ++i) F[static_cast<size_t>(i)] = std::min(std::max(0.0, lo[static_cast<size_t>(i)]), hi[static_cast<size_t>(i)]);
  {
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(nu));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(LeastSquaresObjective, &problem);
    opt.set_ftol_abs(1e-32);
    opt.set_xtol_rel(1e-15);
    opt.set_maxeval(2000);
    RunNlopt(opt, F, "bounded least-squares");
  }
  Eigen::VectorXd F_ls = Eigen::Map<const Eigen::VectorXd>(F.data(), nu);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  problem.Evaluate(F_ls, r, J);
  if (r.cwiseAbs().maxCoeff() > 1e-7) {
    throw std::invalid_argument(fmt::format(
        "FindTrim(): no input within the bounds makes the operating point an equilibrium of {}: the best thrust "
        "[{}] leaves ‖f‖∞ = {:.3g} in the velocity rows. Fix: widen [inputs] lower/upper or choose an operating point "
        "the actuators can hold",
        model.name, fmt::join(F, ", "), r.cwiseAbs().maxCoeff()));
  }

  // Stage 2: the minimum-norm equilibrium thrust.
  {
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(nu));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(NormObjective, nullptr);
    opt.add_equality_mconstraint(EquilibriumConstraint, &problem, std::vector<double>(m, 1e-14));
    opt.set_xtol_rel(1e-15);
    opt.set_maxeval(2000);
    RunNlopt(opt, F, "minimum-norm");
  }
  Eigen::VectorXd Fv = Eigen::Map<const Eigen::VectorXd>(F.data(), nu);

  // Polish: minimum-norm Gauss–Newton steps on the inputs that are not at a bound.
  for (int iteration = 0; iteration < 50; ++iteration) {
    problem.Evaluate(Fv, r, J);
    if (r.cwiseAbs().maxCoeff() <= 1e-15) break;
    for (int j = 0; j < nu; ++j) {
      if (Fv(j) <= lower(j) || Fv(j) >= upper(j)) J.col(j).setZero();
    }
    const Eigen::VectorXd step = J.completeOrthogonalDecomposition().solve(r);
    Fv = (Fv - step).cwiseMax(lower).cwiseMin(upper);
  }
  problem.Evaluate(Fv, r, J);
  Trim trim{Fv, r.cwiseAbs().maxCoeff()};
  if (!(trim.residual <= kTrimTolerance)) {
    throw std::invalid_argument(fmt::format(
        "FindTrim(): the trim of {} did not reach an equilibrium: ‖f‖∞ = {:.3g} > {:.1g} at thrust [{}]. Fix: widen "
        "[inputs] lower/upper or choose another operating point",
        model.name, trim.residual, kTrimTolerance, fmt::join(F, ", ")));
  }
  return trim;
}

}  // namespace holdfast::gen
