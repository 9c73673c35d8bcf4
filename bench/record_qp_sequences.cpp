// holdfast-record-qp-sequences: records the consecutive-sample QP sequences of the generated
// koch2017 controller in closed loop (bench/closed_loop_sequences.hpp; README in
// tests/data/qp_sequences): at every recorded sample the QP the step solved — H, f = Fx x +
// Fw vec(W) + f0 formed in long double from the controller's maps, the step's bounds — and its
// exact solution from the independent long-double reference (tests/support/reference_box_qp.hpp),
// in the shared file format of tests/data/qp.
// Usage: holdfast-record-qp-sequences <output folder>   (writes <sequence>_kNN.txt and index.csv)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "closed_loop_sequences.hpp"
#include "support/reference_box_qp.hpp"

namespace {

namespace koch = holdfast::generated::koch2017;
constexpr int kNz = 60;

std::string Number(double v) {
  std::string s = fmt::format("{}", v);  // the shortest string that round-trips
  if (s.find_first_of(".eni") == std::string::npos) s += ".0";
  return s;
}

void WriteVector(std::ofstream& out, const Eigen::VectorXd& v) {
  for (int i = 0; i < v.size(); ++i) out << (i ? " " : "") << Number(v(i));
  out << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc != 2) throw std::runtime_error("usage: holdfast-record-qp-sequences <output folder>");
    const std::string folder = argv[1];
    const auto& p = koch::problem();
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::MatrixXd H = Eigen::Map<const RowMajor>(p.hessian, kNz, kNz);
    const holdfast::testing::LongMatrix Fx = Eigen::Map<const RowMajor>(p.state_map, kNz, 12).cast<long double>();
    const holdfast::testing::LongMatrix Fw = Eigen::Map<const RowMajor>(p.preview_map, kNz, 60).cast<long double>();
    const holdfast::testing::LongVector f0 = Eigen::Map<const Eigen::VectorXd>(p.constant_term, kNz).cast<long double>();
    std::ofstream index(folder + "/index.csv");
    if (!index) throw std::runtime_error("holdfast-record-qp-sequences: cannot write " + folder + "/index.csv");
    index << "file,sequence,k,t,n_active,objective,kkt_max,norm_U\n";
    for (const auto& s : holdfast::bench::RecordedSequences()) {
      holdfast::bench::RunClosedLoopSequence(s, [&](int k, double t, const auto& x, const auto& preview, const auto& w) {
        const Eigen::VectorXd preview_vector = Eigen::Map<const Eigen::VectorXd>(preview.data(), 60);
        const holdfast::testing::LongVector f =
            Fx * x.template cast<long double>() + Fw * preview_vector.cast<long double>() + f0;
        const Eigen::VectorXd lb = w.lower, ub = w.upper;
        const Eigen::VectorXd u = holdfast::testing::ReferenceBoxQp(H, f, lb, ub, Eigen::VectorXd(w.solution)).template cast<double>();
        const Eigen::VectorXd fd = f.cast<double>();
        int active = 0;
        double kkt = 0.0;  // the projected gradient over the gradient's scale
        const Eigen::VectorXd g = H * u + fd;
        for (int i = 0; i < kNz; ++i) {
          active += std::min(u(i) - lb(i), ub(i) - u(i)) <= 1e-9 ? 1 : 0;
          const double projected = u(i) <= lb(i) ? std::min(g(i), 0.0) : u(i) >= ub(i) ? std::max(g(i), 0.0) : g(i);
          kkt = std::max(kkt, std::abs(projected) / (1.0 + fd.cwiseAbs().maxCoeff()));
        }
        const std::string file = fmt::format("{}_k{:02d}.txt", s.name, k);
        std::ofstream out(folder + "/" + file);
        out << "n " << kNz << '\n';
        for (int r = 0; r < kNz; ++r) WriteVector(out, H.row(r).transpose());
        WriteVector(out, fd);
        WriteVector(out, lb);
        WriteVector(out, ub);
        WriteVector(out, u);
        if (!out) throw std::runtime_error("holdfast-record-qp-sequences: cannot write " + folder + "/" + file);
        index << fmt::format("{},{},{},{:.2f},{},{},{:.3e},{}\n", file, s.name, k, t, active,
                             Number(0.5 * u.dot(H * u) + fd.dot(u)), kkt, Number(u.norm()));
        std::printf("%-28s t %5.2f active %2d\n", file.c_str(), t, active);
      });
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
