// holdfast-target-vectors: writes the inputs of the onboard-target checks as a C++ header
// (docs/targets.md, "Test vectors"). Host only; the images include the header.
//
//   holdfast-target-vectors <tests/data/qp folder> <output header>
//
// Three sets of controller steps, each with the measured state, the reference, the preview and
// the expected thrust:
//   stress    the 10 recovery instances tests/data/qp/stress_*.txt, stepped cold. The files store
//             f, not the state: support/qp_states.hpp recovers it through the generated Fx. The
//             expected thrust is F_trim + U*_0 of the file (an exact active-set solution).
//   recovery  a recorded closed loop: koch2017 plant (RK4, 1 ms) from x = 2 m, z = 1 m,
//             θ = 20°, ψ = 30° at rest, no disturbance, 25 samples (5 s), warm-started in order.
//   pitch     a recorded closed loop: the thesis pitch ramp on w5 with a certain (c = 1) preview,
//             samples 4.0 s to 11.0 s (36), warm-started in order; no bound is active.
// The recorded sets expect the thrust the double controller gave here, with its certified bound.
// Every number is written as a hexadecimal floating literal, so the images read exactly the
// doubles the host used.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/simulator.hpp"
#include "koch2017/koch2017.hpp"
#include "support/qp_instance.hpp"
#include "support/qp_states.hpp"

namespace {

namespace ctl = holdfast::generated::koch2017;
using Model = holdfast::models::Koch2017;

struct Vector {
  std::string label;
  std::string set;
  bool continues = false;  // warm start from the previous vector's step
  ctl::StateVector state = ctl::StateVector::Zero();
  ctl::StateVector reference = ctl::StateVector::Zero();
  ctl::PreviewMatrix preview = ctl::PreviewMatrix::Zero();
  ctl::InputVector thrust = ctl::InputVector::Zero();
  double bound = 0.0;  // certified ‖U − U*‖₂ of `thrust`'s solve (0: exact)
};

std::string Hex(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", v);
  return buffer;
}

template <typename Derived>
std::string List(const Eigen::DenseBase<Derived>& m) {
  std::string out = "{";
  for (Eigen::Index i = 0; i < m.size(); ++i) out += (i ? ", " : "") + Hex(m.derived().data()[i]);
  return out + "}";
}

Eigen::MatrixXd RowMajor(const double* data, int rows, int cols) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data, rows, cols);
}

/// The 10 stress instances, with the state recovered from f.
std::vector<Vector> StressVectors(const std::string& folder) {
  const ctl::Problem& p = ctl::problem();
  constexpr int nz = ctl::kNumDecisionVariables;
  const Eigen::MatrixXd state_map = RowMajor(p.state_map, nz, ctl::kNumStates);
  const Eigen::MatrixXd preview_map = RowMajor(p.preview_map, nz, ctl::kNumPreviewed * ctl::kHorizon);
  const Eigen::VectorXd constant_term = Eigen::Map<const Eigen::VectorXd>(p.constant_term, nz);
  const Eigen::VectorXd trim = Eigen::Map<const Eigen::VectorXd>(p.trim_input, ctl::kNumInputs);
  std::vector<Vector> out;
  for (const std::string& file : holdfast::testing::QpInstanceFiles(folder)) {
    if (file.find("/stress_") == std::string::npos) continue;
    const holdfast::testing::QpInstance instance = holdfast::testing::ReadQpInstance(file);
    const auto scenario = holdfast::testing::ScenarioOf(file);
    const Eigen::MatrixXd preview =
        holdfast::testing::ScenarioPreview(scenario, ctl::kNumPreviewed, ctl::kHorizon, ctl::kSampleTime);
    double misfit = 0.0;
    const Eigen::VectorXd dx = holdfast::testing::RecoverStateDeviation(state_map, preview_map, constant_term,
                                                                        instance.linear, preview, &misfit);
    if (!(misfit < 1e-9)) throw std::runtime_error("state recovery misfit " + std::to_string(misfit) + " for " + file);
    Vector v;
    v.label = instance.name.substr(0, instance.name.size() - 4);  // without ".txt"
    v.set = "stress";
    v.state = Eigen::Map<const ctl::StateVector>(p.operating_state) + ctl::StateVector(dx);
    v.reference = Eigen::Map<const ctl::StateVector>(p.operating_state);
    v.preview = preview;
    v.thrust = trim + instance.solution.head(ctl::kNumInputs);
    out.push_back(v);
  }
  if (out.size() != 10) throw std::runtime_error("expected 10 stress instances in " + folder);
  return out;
}

/// A closed loop of the double controller on the plant; records samples k_first … k_last.
std::vector<Vector> ClosedLoop(const std::string& set, const ctl::StateVector& x0, int disturbance_channel,
                               double certainty, int k_first, int k_last) {
  const holdfast::models::Simulator<Model> plant(Model{});
  const auto w = [&](double t) {
    Model::Disturbance<double> d = Model::Disturbance<double>::Zero();
    if (disturbance_channel >= 0) d(disturbance_channel) = holdfast::testing::ThesisRamp(t);
    return d;
  };
  const holdfast::testing::InstanceScenario scenario{0.0, disturbance_channel, certainty};
  ctl::Workspace workspace;
  ctl::Reset(workspace);
  Model::State<double> x = x0;
  std::vector<Vector> out;
  for (int k = 0; k <= k_last; ++k) {
    const double t = k * ctl::kSampleTime;
    holdfast::testing::InstanceScenario s = scenario;
    s.time = t;
    Vector v;
    v.set = set;
    v.continues = k > k_first;
    v.state = x;
    v.preview = holdfast::testing::ScenarioPreview(s, ctl::kNumPreviewed, ctl::kHorizon, ctl::kSampleTime);
    const auto info = ctl::Step(v.state, v.reference, v.preview, workspace, v.thrust);
    if (info.status == holdfast::runtime::SolveStatus::kInvalidInput) throw std::runtime_error("invalid step in " + set);
    v.bound = info.optimality;
    char label[32];
    std::snprintf(label, sizeof label, "%s_t%05.2f", set.c_str(), t);
    v.label = label;
    if (k >= k_first) out.push_back(v);
    plant.Advance(x, v.thrust, w, t, ctl::kSampleTime);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: holdfast-target-vectors <tests/data/qp folder> <output header>\n");
    return 2;
  }
  try {
    std::vector<Vector> vectors = StressVectors(argv[1]);
    ctl::StateVector recovery_start = ctl::StateVector::Zero();
    recovery_start(Model::kNorth) = 2.0;
    recovery_start(Model::kDown) = 1.0;
    recovery_start(Model::kPitch) = 20.0 * M_PI / 180.0;
    recovery_start(Model::kYaw) = 30.0 * M_PI / 180.0;
    for (const Vector& v : ClosedLoop("recovery", recovery_start, -1, 0.0, 0, 24)) vectors.push_back(v);
    for (const Vector& v : ClosedLoop("pitch", ctl::StateVector::Zero(), 4, 1.0, 20, 55)) vectors.push_back(v);

    std::ostringstream out;
    out << "// Generated by holdfast-target-vectors (tests/targets/vectors.cpp) from tests/data/qp/stress_*.txt\n"
           "// and two recorded closed loops of the koch2017 controller. DO NOT EDIT: rebuilt with the tests.\n"
           "#pragma once\n\n"
           "namespace holdfast::target_vectors {\n\n"
           "inline constexpr int kNumStates = "
        << ctl::kNumStates << ";\ninline constexpr int kNumInputs = " << ctl::kNumInputs
        << ";\ninline constexpr int kPreviewSize = " << ctl::kNumPreviewed * ctl::kHorizon
        << ";  // PreviewMatrix storage order (column j = step j)\n\n"
           "enum class Set { kStress, kRecovery, kPitch };\n\n"
           "struct Vector {\n"
           "  const char* label;\n"
           "  Set set;\n"
           "  bool continues;                 ///< false: Reset() first; true: warm start from the previous step\n"
           "  double state[kNumStates];       ///< measured state\n"
           "  double reference[kNumStates];   ///< x_ref\n"
           "  double preview[kPreviewSize];   ///< previewed disturbance\n"
           "  double thrust[kNumInputs];      ///< expected thrust [N] (double controller here; stress: exact U*)\n"
           "  double bound;                   ///< its certified bound on ‖U − U*‖₂ [N] (stress: 0)\n"
           "};\n\n"
           "inline constexpr Vector kVectors[] = {\n";
    for (const Vector& v : vectors) {
      const char* set = v.set == "stress" ? "Set::kStress" : v.set == "recovery" ? "Set::kRecovery" : "Set::kPitch";
      out << "    {\"" << v.label << "\", " << set << ", " << (v.continues ? "true" : "false") << ",\n     "
          << List(v.state) << ",\n     " << List(v.reference) << ",\n     " << List(v.preview) << ",\n     "
          << List(v.thrust) << ", " << Hex(v.bound) << "},\n";
    }
    out << "};\n\ninline constexpr int kNumVectors = " << vectors.size() << ";\n\n}  // namespace holdfast::target_vectors\n";
    // Write only on change, so that the images are not rebuilt for nothing.
    std::string old;
    {
      std::ifstream in(argv[2]);
      std::stringstream buffer;
      buffer << in.rdbuf();
      old = buffer.str();
    }
    if (old != out.str()) {
      std::ofstream file(argv[2]);
      file << out.str();
      if (!file) throw std::runtime_error(std::string("cannot write ") + argv[2]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast-target-vectors: %s\n", e.what());
    return 1;
  }
  return 0;
}
