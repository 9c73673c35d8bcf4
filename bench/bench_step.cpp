// holdfast-bench-step: the generated koch2017 controller step — forming the linear term from
// state and preview, the QP solve, the thrust — on the shared QP instances (their states
// recovered from f) and on states recorded from the closed loop, in units of one 60×60
// fixed-size mat-vec timed in the same run. Ends with a summary table (docs/solver.md §7).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/simulator.hpp"
#include "koch2017/koch2017.hpp"
#include "support/qp_instance.hpp"
#include "support/qp_states.hpp"

namespace {

namespace ctl = holdfast::generated::koch2017;

struct StepCase {
  std::string set;            // pitch | surge | stress | closed_loop_pitch | closed_loop_surge
  ctl::StateVector state;
  ctl::PreviewMatrix preview;
  Eigen::Matrix<double, 60, 1> solution;  // U* where known (instances), else NaN
};

Eigen::MatrixXd RowMajorMatrix(const double* data, int rows, int cols) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data, rows, cols);
}

std::vector<StepCase> InstanceCases() {
  const auto& p = ctl::problem();
  const Eigen::MatrixXd Fx = RowMajorMatrix(p.state_map, 60, 12), Fw = RowMajorMatrix(p.preview_map, 60, 60);
  const Eigen::VectorXd f0 = Eigen::Map<const Eigen::VectorXd>(p.constant_term, 60);
  std::vector<StepCase> cases;
  for (const std::string& file : holdfast::testing::QpInstanceFiles(HOLDFAST_TEST_DATA_DIR "/qp")) {
    const auto instance = holdfast::testing::ReadQpInstance(file);
    const auto scenario = holdfast::testing::ScenarioOf(file);
    const Eigen::MatrixXd preview = holdfast::testing::ScenarioPreview(scenario, 6, 10, ctl::kSampleTime);
    const std::string name = file.substr(file.find_last_of('/') + 1);
    StepCase c;
    c.set = name.substr(0, name.find('_'));
    c.state = holdfast::testing::RecoverStateDeviation(Fx, Fw, f0, instance.linear, preview, nullptr);
    c.preview = preview;
    c.solution = instance.solution;
    cases.push_back(c);
  }
  return cases;
}

/// States and previews at every sample of the thesis closed loop (pitch c = 100 %, surge c = 0 %).
std::vector<StepCase> ClosedLoopCases(int channel, double certainty, const std::string& set) {
  using Model = holdfast::models::Koch2017;
  const holdfast::models::Simulator<Model> plant(Model{}, 1e-3);
  auto w = [channel](double t) {
    Model::Disturbance<double> d = Model::Disturbance<double>::Zero();
    d(channel) = holdfast::testing::ThesisRamp(t);
    return d;
  };
  auto workspace = std::make_unique<ctl::Workspace>();
  ctl::Reset(*workspace);
  Model::State<double> x = Model::State<double>::Zero();
  std::vector<StepCase> cases;
  for (int k = 0; k < 200; ++k) {
    StepCase c;
    c.set = set;
    c.state = x;
    for (int j = 0; j < 10; ++j) c.preview.col(j) = certainty * w((k + j) * ctl::kSampleTime);
    c.solution.setConstant(std::nan(""));
    ctl::InputVector thrust;
    (void)ctl::Step(c.state, ctl::StateVector::Zero(), c.preview, *workspace, thrust);
    plant.Advance(x, thrust, w, k * ctl::kSampleTime, ctl::kSampleTime);
    cases.push_back(c);
  }
  return cases;
}

const std::vector<StepCase>& AllCases() {
  static const std::vector<StepCase> cases = [] {
    std::vector<StepCase> all = InstanceCases();
    for (const auto& c : ClosedLoopCases(4, 1.0, "closed_loop_pitch")) all.push_back(c);
    for (const auto& c : ClosedLoopCases(0, 0.0, "closed_loop_surge")) all.push_back(c);
    return all;
  }();
  return cases;
}

struct Record {
  double seconds_per_step = 0.0;
  double max_error = 0.0;
  int iterations = -1;  // -1: slot of another set's case
  bool converged = true;
};
std::map<std::string, std::vector<Record>>& Records() {
  static std::map<std::string, std::vector<Record>> records;
  return records;
}

void BM_MatVec(benchmark::State& state) {
  const Eigen::Map<const Eigen::Matrix<double, 60, 60>> H(ctl::problem().hessian);
  Eigen::Matrix<double, 60, 1> x = Eigen::Matrix<double, 60, 1>::Constant(0.5), y;
  for (auto _ : state) {
    y.noalias() = H * x;
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    x(0) = y(1) * 1e-9 + 0.5;
  }
}

enum class Mode { kCold, kShiftedWarm };

/// One case, one mode: Reset() (cold) or the instance's own U* as the previous solution, which
/// Step() shifts by one stage (the shifted warm start of a real closed loop).
void BM_Step(benchmark::State& state, size_t index, Mode mode) {
  const StepCase& c = AllCases()[index];
  auto workspace = std::make_unique<ctl::Workspace>();
  ctl::InputVector thrust;
  holdfast::runtime::StepInfo info;
  const ctl::StateVector reference = ctl::StateVector::Zero();
  // Reset() (two flags) and copying U* (60 doubles) stay inside the timed loop: pausing the
  // timer costs more than a whole unconstrained step.
  const bool warm = mode == Mode::kShiftedWarm && c.solution.allFinite();
  for (auto _ : state) {
    ctl::Reset(*workspace);
    if (warm) {
      workspace->solution = c.solution;
      workspace->has_solution = true;
    }
    info = ctl::Step(c.state, reference, c.preview, *workspace, thrust);
    benchmark::DoNotOptimize(thrust.data());
  }
  Record r;
  r.seconds_per_step = 0.0;  // filled by the reporter from the benchmark's own timing
  r.max_error = c.solution.allFinite() ? (workspace->solution - c.solution).cwiseAbs().maxCoeff() : 0.0;
  r.iterations = info.newton_iterations + info.gradient_iterations;
  r.converged = info.status == holdfast::runtime::SolveStatus::kConverged;
  state.counters["iterations"] = r.iterations;
  state.counters["error_N"] = r.max_error;
  auto& records = Records()[c.set + (mode == Mode::kCold ? "/cold" : "/shifted_warm")];
  if (records.size() <= index) records.resize(index + 1);
  records[index] = r;  // the last run of this case (the benchmark calls the function several times)
}

/// Records median CPU time per benchmark name prefix for the summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration) continue;
      const std::string name = run.benchmark_name();
      const double seconds = run.GetAdjustedCPUTime() * 1e-9;  // default unit ns
      if (name.rfind("matvec", 0) == 0) {
        matvec_seconds_ = seconds;
      } else {
        const std::string group = name.substr(0, name.rfind('/'));
        times_[group].push_back(seconds);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double matvec_seconds_ = 0.0;
  std::map<std::string, std::vector<double>> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RegisterBenchmark("matvec/60x60", BM_MatVec);
  const auto& cases = AllCases();
  for (size_t i = 0; i < cases.size(); ++i) {
    for (Mode mode : {Mode::kCold, Mode::kShiftedWarm}) {
      if (mode == Mode::kShiftedWarm && !cases[i].solution.allFinite()) continue;
      const std::string name = "step/" + cases[i].set + (mode == Mode::kCold ? "/cold" : "/shifted_warm") + "/" + std::to_string(i);
      benchmark::RegisterBenchmark(name.c_str(), [i, mode](benchmark::State& s) { BM_Step(s, i, mode); });
    }
  }
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nGenerated koch2017 step (forming f from state and preview + solve + thrust), CPU time per step;\n"
              "mv = one 60x60 fixed-size mat-vec in this run (%.3f us); budget 0.2 s.\n\n",
              reporter.matvec_seconds_ * 1e6);
  std::printf("%-28s %5s %10s %10s %8s %8s %12s %10s %12s\n", "set/mode", "n", "median us", "max us", "median mv",
              "max mv", "max |U-U*|", "converged", "max/budget");
  for (auto& [group, times] : reporter.times_) {
    std::sort(times.begin(), times.end());
    const std::string key = group.substr(group.find('/') + 1);
    const auto& records = Records()[key];
    double error = 0.0;
    int converged = 0;
    int counted = 0;
    for (const Record& r : records) {
      if (r.iterations < 0) continue;
      error = std::max(error, r.max_error);
      converged += r.converged;
      ++counted;
    }
    // The median of an even count is the mean of the two middle values (as in holdfast-bench).
    const size_t n = times.size();
    const double median = n % 2 == 1 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
    const double worst = times.back();
    std::printf("%-28s %5zu %10.3f %10.3f %8.1f %8.1f %12.2g %6d/%-3zu %12.2g\n", key.c_str(), times.size(), median * 1e6,
                worst * 1e6, median / reporter.matvec_seconds_, worst / reporter.matvec_seconds_, error, converged,
                static_cast<size_t>(counted), worst / 0.2);
  }
  benchmark::Shutdown();
  return 0;
}
