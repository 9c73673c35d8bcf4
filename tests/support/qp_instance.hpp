#pragma once
// Reader for the QP instances in tests/data/qp (format: tests/data/qp/README.md).
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace holdfast::testing {

struct QpInstance {
  std::string name;
  Eigen::MatrixXd hessian;
  Eigen::VectorXd linear, lower, upper, solution;
};

inline Eigen::VectorXd ReadNumbers(std::istream& in, int n) {
  Eigen::VectorXd v(n);
  std::string token;
  for (int i = 0; i < n; ++i) {
    if (!(in >> token)) throw std::runtime_error("ReadNumbers(): file ends early");
    v(i) = std::strtod(token.c_str(), nullptr);
  }
  return v;
}

inline QpInstance ReadQpInstance(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("ReadQpInstance(): cannot open " + path);
  std::string tag;
  int n = 0;
  in >> tag >> n;
  QpInstance qp;
  qp.name = path.substr(path.find_last_of('/') + 1);
  qp.hessian.resize(n, n);
  for (int i = 0; i < n; ++i) qp.hessian.row(i) = ReadNumbers(in, n).transpose();
  qp.linear = ReadNumbers(in, n);
  qp.lower = ReadNumbers(in, n);
  qp.upper = ReadNumbers(in, n);
  qp.solution = ReadNumbers(in, n);
  return qp;
}

/// File names of all instances, from index.csv.
inline std::vector<std::string> QpInstanceFiles(const std::string& folder) {
  std::ifstream in(folder + "/index.csv");
  std::string line;
  std::vector<std::string> files;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty()) files.push_back(folder + "/" + line.substr(0, line.find(',')));
  }
  return files;
}

}  // namespace holdfast::testing
