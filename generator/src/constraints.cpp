#include "holdfast/gen/constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace holdfast::gen {

Eigen::MatrixXd DisturbancePrediction(const DiscreteModel& discrete, const Eigen::MatrixXd& disturbance_input, int horizon) {
  const Eigen::Index nx = discrete.state.rows(), nd = disturbance_input.cols();
  Eigen::MatrixXd lambda_d(horizon * nx, nd);
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(nx, nd), term = disturbance_input;
  for (int j = 0; j < horizon; ++j) {
    sum += term;
    lambda_d.middleRows(j * nx, nx) = sum;
    term = discrete.state * term;
  }
  return lambda_d;
}

ConstraintRows BuildConstraintRows(const ControllerSpec& spec, const CondensedQp& qp, const Eigen::VectorXd& trim_input,
                                   const Eigen::MatrixXd& disturbance_prediction) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const int nx = qp.num_states, nu = qp.num_inputs, np = qp.num_previewed, N = qp.horizon;
  const int nd = static_cast<int>(disturbance_prediction.cols());
  const int nz = qp.num_decision_variables(), nq = 2 * nx + np * N + nd;
  ConstraintRows rows;
  // Count first: one row per finite side of a step, a slack per step (the soft rows' first).
  for (const ConstraintSpec& c : spec.constraints) {
    const int steps = c.last_step - c.first_step + 1;
    const int sides = (std::isfinite(c.lower) ? 1 : 0) + (std::isfinite(c.upper) ? 1 : 0);
    rows.num_rows += sides * steps;
    rows.num_slacks += steps;
    rows.num_soft_slacks += c.soft ? steps : 0;
  }
  const int nc = rows.num_rows, ns = rows.num_slacks;
  rows.matrix = Eigen::MatrixXd::Zero(nc, nz + ns);
  rows.parameter_map = Eigen::MatrixXd::Zero(nc, nq);
  rows.offset = Eigen::VectorXd::Zero(nc);
  rows.lower = Eigen::VectorXd::Constant(nc, -kInfinity);
  rows.upper = Eigen::VectorXd::Constant(nc, kInfinity);
  rows.slack_price = Eigen::VectorXd::Zero(ns);
  rows.slack_quadratic = Eigen::VectorXd::Zero(ns);
  rows.slack_upper = Eigen::VectorXd::Constant(ns, 1e6);  // the step's signal limit, in row units
  // Default quadratic price: λ_max(H), which leaves cond(H_s) and the certificate's modulus λ_min as H's.
  const double default_quadratic = qp.eigenvalue_max;

  int r = 0, next_soft = 0, next_hard = rows.num_soft_slacks;
  for (size_t index = 0; index < spec.constraints.size(); ++index) {
    const ConstraintSpec& c = spec.constraints[index];
    const double design = c.design_violation > 0.0 ? c.design_violation
                          : (std::isfinite(c.lower) && std::isfinite(c.upper) && c.upper > c.lower) ? c.upper - c.lower
                                                                                                      : 1.0;
    double largest_multiplier = 0.0;
    int largest_step = c.first_step;
    const int first_slack = c.soft ? next_soft : next_hard;
    for (int k = c.first_step; k <= c.last_step; ++k) {
      const int s = c.soft ? next_soft++ : next_hard++;
      Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(nz);
      Eigen::RowVectorXd map = Eigen::RowVectorXd::Zero(nq);
      double offset = c.state_coefficients.dot(spec.operating_state) + c.input_coefficients.dot(trim_input);
      if (k == 0) {
        map.head(nx) = c.state_coefficients.transpose();
      } else {
        const int row = (k - 1) * nx;
        g += c.state_coefficients.transpose() * qp.prediction_input.middleRows(row, nx);
        map.head(nx) = c.state_coefficients.transpose() * qp.prediction_state.middleRows(row, nx);
        if (np > 0) map.segment(2 * nx, np * N) = c.state_coefficients.transpose() * qp.prediction_disturbance.middleRows(row, nx);
        if (nd > 0) map.tail(nd) = c.state_coefficients.transpose() * disturbance_prediction.middleRows(row, nx);
        offset += c.state_coefficients.dot(qp.prediction_affine.segment(row, nx));
      }
      if (k < N) g.segment(qp.BlockOf(k) * nu, nu) += c.input_coefficients.transpose();  // the block that holds step k
      const double scale = c.state_coefficients.cwiseAbs().sum() * qp.prediction_input.cwiseAbs().maxCoeff() +
                           c.input_coefficients.cwiseAbs().sum();
      if (!(g.norm() > 1e-12 * scale)) {
        throw std::invalid_argument(fmt::format(
            "BuildConstraintRows(): {}: [[constraints]] \"{}\" at step {} does not depend on the inputs (|g| = {:.3g}): no thrust "
            "can change it, so the row would be infeasible or idle. Fix: start its steps later (steps = [{}, {}]) or "
            "constrain a signal the inputs reach at that step",
            spec.source_path, c.name, k, g.norm(), k + 1, c.last_step));
      }
      const double curvature = g * qp.hessian_inverse * g.transpose();
      const double multiplier = design / curvature;
      if (multiplier > largest_multiplier) {
        largest_multiplier = multiplier;
        largest_step = k;
      }
      const std::string base = fmt::format("{}[k={}]", c.name, k);
      const auto add = [&](double lower, double upper, double slack_sign, const char* side) {
        rows.matrix.row(r).head(nz) = g;
        rows.matrix(r, nz + s) = slack_sign;
        rows.parameter_map.row(r) = map;
        rows.offset(r) = offset;
        rows.lower(r) = lower;
        rows.upper(r) = upper;
        rows.row_names.push_back(base + side);
        ++r;
      };
      if (std::isfinite(c.lower)) add(c.lower, kInfinity, 1.0, ".lower");
      if (std::isfinite(c.upper)) add(-kInfinity, c.upper, -1.0, ".upper");
    }
    const int end_slack = c.soft ? next_soft : next_hard;
    // J = 2 (½UᵀHU + fᵀU): the spec's weights are in J's units, the QP's in half of them.
    const double derived = 10.0 * largest_multiplier;
    const double quadratic = c.quadratic_weight > 0.0 ? c.quadratic_weight : default_quadratic;
    if (!c.soft) {
      // A hard row's slack is used only when the hard rows have no common point with the box:
      // the step then returns the least-violation plan, at 1000 times the soft rule's price.
      const double hard_price = 1000.0 * derived;
      for (int k = first_slack; k < end_slack; ++k) {
        rows.slack_price(k) = hard_price;
        rows.slack_quadratic(k) = quadratic;
      }
      rows.report.push_back(fmt::format(
          "hard constraint \"{}\": when the hard rows cannot all be met, the step returns the plan of least violation "
          "(status infeasible), each unit of violation priced {:.6g} in the QP (1000 x the soft rule's {:.6g})",
          c.name, hard_price, derived));
      continue;
    }
    const double price = c.weight > 0.0 ? 0.5 * c.weight : derived;
    for (int k = first_slack; k < end_slack; ++k) {
      rows.slack_price(k) = price;
      rows.slack_quadratic(k) = quadratic;
    }
    std::string line = fmt::format(
        "soft constraint \"{}\": l1 weight {:.6g} (cost units per unit of violation; QP price {:.6g}), quadratic {:.6g}. "
        "A row active alone whose unconstrained plan violates it by {:.6g} needs a multiplier of {:.6g} (largest at step {}); ",
        c.name, 2.0 * price, price, quadratic, design, largest_multiplier, largest_step);
    if (c.weight > 0.0) {
      line += price > largest_multiplier
                  ? fmt::format("the given weight is {:.3g} times that, so the row holds whenever it can for violations up to {:.6g}",
                                price / largest_multiplier, design * price / largest_multiplier)
                  : fmt::format("the given weight is below it: the row gives way for violations above {:.6g} even when it could "
                                "hold. Fix: raise weight above {:.6g}, or leave it out (derived)",
                                design * price / largest_multiplier, 2.0 * largest_multiplier);
    } else {
      line += fmt::format("derived weight = 10 x that (other active constraints raise the multiplier), holding the row "
                          "whenever it can for violations up to about {:.6g}",
                          10.0 * design);
    }
    rows.report.push_back(line);
  }
  return rows;
}

}  // namespace holdfast::gen
