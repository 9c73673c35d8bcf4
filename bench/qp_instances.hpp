#pragma once
// Host-side loader for tests/data/qp/*.txt (format: tests/data/qp/README.md), shared by the
// runtime tests and the benchmarks. Computes the offline data the generator would emit:
// M = H⁻¹ (Cholesky plus one step of iterative refinement) and the eigenvalue bounds.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace holdfast::qp_data {

inline constexpr int kNumVariables = 60;
using Vector = Eigen::Matrix<double, kNumVariables, 1>;
using Matrix = Eigen::Matrix<double, kNumVariables, kNumVariables>;

struct QpInstance {
  std::string name;  // file stem, e.g. "stress_t00.00"
  std::string set;   // "pitch", "surge" or "stress"
  Matrix hessian;
  Vector linear, lower, upper, solution;
  int num_active = 0;  // active bounds at the stored solution
};

/// The offline data shared by all instances (H is the same in every file).
struct QpOffline {
  Matrix hessian, inverse_hessian;
  double min_eigenvalue = 0, max_eigenvalue = 0;  // rounded outwards by a relative 1e-9
  double hessian_norm = 0;  // max_i Σ_j |H_ij| (rounded up by a relative 1e-12)
};

inline bool ReadVector(std::istream& in, int n, double* out) {
  for (int i = 0; i < n; ++i) {
    std::string token;
    if (!(in >> token)) return false;
    out[i] = std::strtod(token.c_str(), nullptr);  // shortest round-trip text: bit-exact
  }
  return true;
}

inline bool LoadQpInstance(const std::string& path, QpInstance& qp) {
  std::ifstream in(path);
  std::string tag;
  int n = 0;
  if (!(in >> tag >> n) || tag != "n" || n != kNumVariables) return false;
  Eigen::Matrix<double, kNumVariables, kNumVariables, Eigen::RowMajor> h;
  if (!ReadVector(in, n * n, h.data())) return false;
  qp.hessian = h;
  if (!ReadVector(in, n, qp.linear.data()) || !ReadVector(in, n, qp.lower.data()) ||
      !ReadVector(in, n, qp.upper.data()) || !ReadVector(in, n, qp.solution.data())) {
    return false;
  }
  const std::string file = path.substr(path.find_last_of('/') + 1);
  qp.name = file.substr(0, file.size() - 4);
  qp.set = qp.name.substr(0, qp.name.find('_'));
  qp.num_active = 0;
  for (int i = 0; i < n; ++i) {
    const double gap = std::min(qp.solution(i) - qp.lower(i), qp.upper(i) - qp.solution(i));
    qp.num_active += gap <= 1e-9 ? 1 : 0;
  }
  return true;
}

/// All instances listed in index.csv, in its order.
inline std::vector<QpInstance> LoadAllQpInstances(const std::string& qp_dir) {
  std::vector<QpInstance> all;
  std::ifstream index(qp_dir + "/index.csv");
  std::string line;
  std::getline(index, line);  // header
  while (std::getline(index, line)) {
    const std::string file = line.substr(0, line.find(','));
    QpInstance qp;
    if (!file.empty() && LoadQpInstance(qp_dir + "/" + file, qp)) all.push_back(std::move(qp));
  }
  return all;
}

inline QpOffline ComputeOffline(const Matrix& hessian) {
  QpOffline off;
  off.hessian = hessian;
  const Eigen::LLT<Matrix> llt(hessian);
  Matrix inverse = llt.solve(Matrix::Identity());
  inverse += llt.solve(Matrix::Identity() - hessian * inverse);  // one refinement step
  off.inverse_hessian = 0.5 * (inverse + inverse.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(hessian, Eigen::EigenvaluesOnly);
  off.min_eigenvalue = eig.eigenvalues()(0) * (1 - 1e-9);
  off.max_eigenvalue = eig.eigenvalues()(kNumVariables - 1) * (1 + 1e-9);
  off.hessian_norm = hessian.cwiseAbs().rowwise().sum().maxCoeff() * (1 + 1e-12);
  return off;
}

}  // namespace holdfast::qp_data
