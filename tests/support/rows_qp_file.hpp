#pragma once
// The stored constrained QP instances (tests/data/qp_rows/README.md): reading, writing, and the
// interior-point reference solution of one (tests/support/reference_rows_qp.hpp).
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>
#include <fmt/format.h>

#include "reference_rows_qp.hpp"

namespace holdfast::test {

/// min ½ xᵀHx + fᵀx  s.t.  lower ≤ x ≤ upper,  row_lower ≤ G x ≤ row_upper (±inf: absent).
struct RowsQpFile {
  Eigen::MatrixXd hessian;
  Eigen::VectorXd linear, lower, upper;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;
  Eigen::VectorXd row_lower, row_upper;
  Eigen::VectorXd solution;  ///< x*
  int slacks = 0;            ///< the last `slacks` variables are slacks (decoupled, priced ρ s + ½ q s²)
};

/// Writes `qp` in the format of tests/data/qp_rows/README.md (shortest round-trip numbers).
inline void WriteRowsQpFile(const std::string& path, const RowsQpFile& qp) {
  std::string out = fmt::format("n {} m {} s {}\n", qp.hessian.rows(), qp.rows.rows(), qp.slacks);
  const auto line = [&](const auto& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{}", v(i), i + 1 < v.size() ? " " : "\n");
  };
  for (Eigen::Index i = 0; i < qp.hessian.rows(); ++i) line(qp.hessian.row(i));
  line(qp.linear);
  line(qp.lower);
  line(qp.upper);
  for (Eigen::Index i = 0; i < qp.rows.rows(); ++i) line(qp.rows.row(i));
  line(qp.row_lower);
  line(qp.row_upper);
  line(qp.solution);
  std::ofstream file(path, std::ios::binary);
  if (!(file << out)) throw std::runtime_error(fmt::format("WriteRowsQpFile: cannot write {}", path));
}

/// Reads a file written by WriteRowsQpFile; throws naming the file on a malformed one.
inline RowsQpFile ReadRowsQpFile(const std::string& path) {
  std::ifstream file(path);
  std::string tag_n, tag_m, tag_s;
  int n = 0, m = 0, slacks = 0;
  if (!(file >> tag_n >> n >> tag_m >> m >> tag_s >> slacks) || tag_n != "n" || tag_m != "m" || tag_s != "s" || n <= 0 || m < 0 ||
      slacks < 0 || slacks > n) {
    throw std::runtime_error(fmt::format("ReadRowsQpFile: {}: expected the header \"n <vars> m <rows> s <slacks>\"", path));
  }
  const auto read = [&](Eigen::Index count, double* out) {
    for (Eigen::Index i = 0; i < count; ++i) {
      std::string word;
      if (!(file >> word)) throw std::runtime_error(fmt::format("ReadRowsQpFile: {}: file ends early", path));
      out[i] = std::strtod(word.c_str(), nullptr);  // strtod reads "inf" and "-inf"
    }
  };
  RowsQpFile qp;
  qp.slacks = slacks;
  qp.hessian.resize(n, n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> h(n, n);
  read(n * n, h.data());
  qp.hessian = h;
  qp.linear.resize(n);
  qp.lower.resize(n);
  qp.upper.resize(n);
  read(n, qp.linear.data());
  read(n, qp.lower.data());
  read(n, qp.upper.data());
  qp.rows.resize(m, n);
  read(static_cast<Eigen::Index>(m) * n, qp.rows.data());
  qp.row_lower.resize(m);
  qp.row_upper.resize(m);
  read(m, qp.row_lower.data());
  read(m, qp.row_upper.data());
  qp.solution.resize(n);
  read(n, qp.solution.data());
  return qp;
}

/// x* of `qp` by the interior-point reference on A x ≤ b (the box and every finite row bound).
inline Eigen::VectorXd SolveRowsQpFileByInteriorPoint(const RowsQpFile& qp) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::Index n = qp.hessian.rows();
  std::vector<Eigen::VectorXd> a;
  std::vector<double> b;
  for (Eigen::Index i = 0; i < n; ++i) {
    a.push_back(Eigen::VectorXd::Unit(n, i));
    b.push_back(qp.upper(i));
    a.push_back(-Eigen::VectorXd::Unit(n, i));
    b.push_back(-qp.lower(i));
  }
  for (Eigen::Index i = 0; i < qp.rows.rows(); ++i) {
    if (qp.row_upper(i) < kInf) {
      a.push_back(qp.rows.row(i).transpose());
      b.push_back(qp.row_upper(i));
    }
    if (qp.row_lower(i) > -kInf) {
      a.push_back(-qp.rows.row(i).transpose());
      b.push_back(-qp.row_lower(i));
    }
  }
  Eigen::MatrixXd matrix(static_cast<Eigen::Index>(a.size()), n);
  Eigen::VectorXd bound(static_cast<Eigen::Index>(b.size()));
  for (size_t k = 0; k < a.size(); ++k) {
    matrix.row(static_cast<Eigen::Index>(k)) = a[k].transpose();
    bound(static_cast<Eigen::Index>(k)) = b[k];
  }
  const InteriorPointResult ipm = SolveInteriorPoint(qp.hessian, qp.linear, matrix, bound);
  // Polish (as OSQP does, then as a primal-dual active-set method): the interior point stops at a
  // residual relative to the data's largest entry (here the slacks' prices and bounds, 1e6), which
  // on H's smallest eigenvalue (5e-7) leaves U off by up to ~1 N. On a working set of constraints,
  // the equality-constrained KKT system is solved exactly (complete orthogonal decomposition:
  // dependent rows, as neighbouring steps of one bound are, are allowed); starting from the
  // constraints tight at the interior point, the most violated constraint is added or the most
  // negative multiplier dropped until the point is feasible with nonnegative multipliers.
  const Eigen::VectorXd slack = bound - matrix * ipm.x;
  std::vector<char> in_set(static_cast<size_t>(bound.size()), 0);
  for (Eigen::Index k = 0; k < bound.size(); ++k) in_set[static_cast<size_t>(k)] = slack(k) <= 1e-7 * (1.0 + std::abs(bound(k)));
  for (int round = 0; round < 400; ++round) {
    std::vector<Eigen::Index> active;
    for (Eigen::Index k = 0; k < bound.size(); ++k) {
      if (in_set[static_cast<size_t>(k)]) active.push_back(k);
    }
    const Eigen::Index na = static_cast<Eigen::Index>(active.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + na, n + na);
    Eigen::VectorXd rhs(n + na);
    kkt.topLeftCorner(n, n) = qp.hessian;
    rhs.head(n) = -qp.linear;
    for (Eigen::Index k = 0; k < na; ++k) {
      kkt.block(0, n + k, n, 1) = matrix.row(active[static_cast<size_t>(k)]).transpose();
      kkt.block(n + k, 0, 1, n) = matrix.row(active[static_cast<size_t>(k)]);
      rhs(n + k) = bound(active[static_cast<size_t>(k)]);
    }
    const Eigen::VectorXd solved = kkt.completeOrthogonalDecomposition().solve(rhs);
    const Eigen::VectorXd x = solved.head(n);
    // KKT of min ½xᵀHx + fᵀx s.t. A x ≤ b: H x + f + A_Wᵀ ν = 0, ν ≥ 0.
    const Eigen::VectorXd residual = bound - matrix * x;
    Eigen::Index worst = -1;
    double worst_value = 0.0;
    for (Eigen::Index k = 0; k < bound.size(); ++k) {
      const double v = -residual(k) / (1.0 + std::abs(bound(k)));
      if (!in_set[static_cast<size_t>(k)] && v > 1e-11 && v > worst_value) {
        worst_value = v;
        worst = k;
      }
    }
    if (worst >= 0) {
      in_set[static_cast<size_t>(worst)] = 1;
      continue;
    }
    const double nu_scale = 1.0 + (na > 0 ? solved.tail(na).cwiseAbs().maxCoeff() : 0.0);
    Eigen::Index drop = -1;
    double drop_value = 0.0;
    for (Eigen::Index k = 0; k < na; ++k) {
      const double v = -solved(n + k) / nu_scale;
      if (v > 1e-11 && v > drop_value) {
        drop_value = v;
        drop = active[static_cast<size_t>(k)];
      }
    }
    if (drop >= 0) {
      in_set[static_cast<size_t>(drop)] = 0;
      continue;
    }
    return x;
  }
  throw std::runtime_error("SolveRowsQpFileByInteriorPoint: the active-set polish did not settle in 400 rounds");
}

}  // namespace holdfast::test
