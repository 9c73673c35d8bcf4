// holdfast-record-qp-sequences: records consecutive-sample QP sequences of the generated koch2017
// controller in closed loop with the thesis plant (tests/data/qp_sequences/README.md): at every
// sample the QP the step solves — H, f = Fx x + Fw vec(W) + f0 formed in long double, the step's
// bounds — and its exact solution from the independent long-double reference
// (tests/support/reference_box_qp.hpp), in the shared file format of tests/data/qp.
// Usage: holdfast-record-qp-sequences <output folder>   (writes <sequence>_kNN.txt and index.csv)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/simulator.hpp"
#include "koch2017/koch2017.hpp"
#include "support/qp_states.hpp"
#include "support/reference_box_qp.hpp"

namespace {

namespace ctl = holdfast::generated::koch2017;
using Model = holdfast::models::Koch2017;
constexpr int kNz = 60;
constexpr double kDegree = 3.14159265358979323846 / 180.0;

struct Sequence {
  std::string name;
  Model::State<double> initial;         // state deviation at t = 0
  int channel;                          // disturbance channel (w1..w6 = 0..5)
  double amplitude;                     // constant disturbance, or the ramp's end value
  double ramp_end;                      // 0: constant from t = 0; else linear 0 → amplitude over [0, ramp_end]
  double certainty;                     // preview = certainty · w
  int first_sample, samples;            // the recorded samples
};

std::vector<Sequence> Sequences() {
  using S = Model;
  std::vector<Sequence> all;
  Model::State<double> x = Model::State<double>::Zero();
  // Recovery from a large pose offset against a known constant pitch moment.
  x(S::kNorth) = 2.0, x(S::kDown) = 1.0, x(S::kPitch) = 20 * kDegree, x(S::kYaw) = 30 * kDegree;
  all.push_back({"recovery_pitch", x, 4, 20.0, 0.0, 1.0, 0, 16});
  // Recovery against an unknown constant surge force (no preview).
  x.setZero();
  x(S::kNorth) = -1.2, x(S::kEast) = 0.8, x(S::kDown) = -0.5, x(S::kYaw) = -25 * kDegree;
  all.push_back({"recovery_surge", x, 0, 20.0, 0.0, 0.0, 0, 16});
  // A pitch moment ramped past what the thrusters can hold, with preview: saturated for long.
  x.setZero();
  all.push_back({"ramp_pitch", x, 4, 80.0, 4.0, 1.0, 4, 20});
  return all;
}

std::string Number(double v) {
  std::string s = fmt::format("{}", v);  // shortest round trip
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
    const auto& p = ctl::problem();
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::MatrixXd H = Eigen::Map<const RowMajor>(p.hessian, kNz, kNz);
    const Eigen::MatrixXd Fx = Eigen::Map<const RowMajor>(p.state_map, kNz, 12);
    const Eigen::MatrixXd Fw = Eigen::Map<const RowMajor>(p.preview_map, kNz, 60);
    const Eigen::VectorXd f0 = Eigen::Map<const Eigen::VectorXd>(p.constant_term, kNz);
    const holdfast::models::Simulator<Model> plant(Model{}, 1e-3);
    std::ofstream index(folder + "/index.csv");
    index << "file,sequence,k,t,n_active,objective,kkt_max,norm_U\n";
    for (const Sequence& s : Sequences()) {
      auto w = [&s](double t) {
        Model::Disturbance<double> d = Model::Disturbance<double>::Zero();
        d(s.channel) = s.ramp_end > 0.0 ? s.amplitude * std::min(t / s.ramp_end, 1.0) : s.amplitude;
        return d;
      };
      auto workspace = std::make_unique<ctl::Workspace>();
      ctl::Reset(*workspace);
      Model::State<double> x = s.initial;
      for (int k = 0; k < s.first_sample + s.samples; ++k) {
        const double t = k * ctl::kSampleTime;
        ctl::PreviewMatrix preview;
        for (int j = 0; j < 10; ++j) preview.col(j) = s.certainty * w(t + j * ctl::kSampleTime);
        ctl::InputVector thrust;
        (void)ctl::Step(x, ctl::StateVector::Zero(), preview, *workspace, thrust);
        if (k >= s.first_sample) {
          const Eigen::VectorXd preview_vector = Eigen::Map<const Eigen::VectorXd>(preview.data(), 60);
          const holdfast::testing::LongVector f = Fx.cast<long double>() * x.cast<long double>() +
                                                  Fw.cast<long double>() * preview_vector.cast<long double>() +
                                                  f0.cast<long double>();
          const Eigen::VectorXd lb = workspace->lower, ub = workspace->upper;
          const Eigen::VectorXd guess = workspace->solution;
          const holdfast::testing::LongVector exact = holdfast::testing::ReferenceBoxQp(H, f, lb, ub, guess);
          const Eigen::VectorXd u = exact.cast<double>();
          int active = 0;
          for (int i = 0; i < kNz; ++i) active += std::min(u(i) - lb(i), ub(i) - u(i)) <= 1e-9 ? 1 : 0;
          const Eigen::VectorXd fd = f.cast<double>();
          // The KKT residual: the projected gradient relative to the gradient's scale.
          const Eigen::VectorXd g = H * u + fd;
          double kkt = 0.0;
          for (int i = 0; i < kNz; ++i) {
            const double projected = u(i) <= lb(i) ? std::min(g(i), 0.0) : u(i) >= ub(i) ? std::max(g(i), 0.0) : g(i);
            kkt = std::max(kkt, std::abs(projected) / (1.0 + fd.cwiseAbs().maxCoeff()));
          }
          const std::string file = fmt::format("{}_k{:02d}.txt", s.name, k - s.first_sample);
          std::ofstream out(folder + "/" + file);
          out << "n " << kNz << '\n';
          for (int r = 0; r < kNz; ++r) WriteVector(out, H.row(r).transpose());
          WriteVector(out, fd);
          WriteVector(out, lb);
          WriteVector(out, ub);
          WriteVector(out, u);
          if (!out) throw std::runtime_error("holdfast-record-qp-sequences: cannot write " + folder + "/" + file);
          index << fmt::format("{},{},{},{:.2f},{},{},{:.3e},{}\n", file, s.name, k - s.first_sample, t, active,
                               Number(0.5 * u.dot(H * u) + fd.dot(u)), kkt, Number(u.norm()));
          std::printf("%-28s t %5.2f active %2d\n", file.c_str(), t, active);
        }
        plant.Advance(x, thrust, w, t, ctl::kSampleTime);
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
