// holdfast-bench: the onboard box-QP solver (runtime/box_qp.hpp) on the 50 thesis QP instances.
//
//   solve/<mode>/<instance>      double; mode = cold | warm (U* itself, idealised) |
//                                shifted (U* shifted by one stage, last stage repeated)
//   solve_float/cold/<instance>  float
//   rows_nc0/cold/<instance>     the general-row solver (rows_qp.hpp) with no rows: the price of
//                                its generality against the box solver on the same instances
//   nlopt/<instance>             NLopt LD_SLSQP with bounds: the do-it-yourself baseline
//   matvec60                     one 60×60 fixed-size Eigen mat-vec: the unit of the summary
//   matvec60_map                 the same through Eigen::Map (what the solver reads H and M with)
//   form_linear_term_stand_in    f = F [x; w_seq] with a 60×72 F: a STAND-IN for the generated
//                                controller's own linear-term formation (its benchmark replaces it)
//   two_threads/stress_cold      two solvers on two threads at once, each solving all stress
//                                instances; reports each thread's µs per solve
//   caps/*                       the worst case at the iteration caps (unreachable tolerance)
//
// After the Google Benchmark output, a summary table: per set and mode the median and max time
// [µs] and in mat-vec units, iterations, max |U − U*|∞, the fraction of the 0.2 s sample period,
// and the NLopt ratio — all from this same run. Default --benchmark_min_time=0.05.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <nlopt.hpp>

#include "holdfast/runtime/box_qp.hpp"
#include "holdfast/runtime/rows_qp.hpp"
#include "qp_instances.hpp"
#include "support/rows_qp_file.hpp"

namespace {

using holdfast::qp_data::QpInstance;
using holdfast::qp_data::QpOffline;
using holdfast::qp_data::Vector;
using namespace holdfast::runtime;

struct Context {
  std::vector<QpInstance> instances;
  QpOffline offline;
  Eigen::Matrix<float, 60, 60> hessian_float, inverse_float;
  std::vector<std::pair<std::string, holdfast::test::RowsQpFile>> rows_instances;  ///< tests/data/qp_rows
};

Context& Ctx() {
  static Context context;
  return context;
}

BoxQpData<double, 60> DataDouble() {
  const QpOffline& off = Ctx().offline;
  return MakeBoxQpData<double, 60>(off.hessian.data(), off.inverse_hessian.data(), off.min_eigenvalue,
                                   off.max_eigenvalue, off.hessian_norm);
}

BoxQpData<float, 60> DataFloat() {
  const QpOffline& off = Ctx().offline;
  return MakeBoxQpData<float, 60>(Ctx().hessian_float.data(), Ctx().inverse_float.data(),
                                  float(off.min_eigenvalue * 0.99), float(off.max_eigenvalue * 1.01), 0.0f);
}

Vector ShiftByOneStage(const Vector& u) {
  Vector shifted = u;
  shifted.head(54) = u.tail(54);
  return shifted;
}

// ---- result capture for the summary ------------------------------------------------------

struct Row {
  std::string group, set, mode;  // e.g. "solve", "stress", "cold"
  double time_us = 0;  // CPU time per iteration
  double wall_us = 0;  // real time per iteration
  std::map<std::string, double> counters;
};
std::map<std::string, Row>& Rows() {
  static std::map<std::string, Row> rows;
  return rows;
}
std::map<std::string, Row>& Meta() {  // name → group/set/mode, filled at registration
  static std::map<std::string, Row> meta;
  return meta;
}

class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration) continue;
      const std::string name = run.benchmark_name();
      std::string key = name.substr(0, name.find("/real_time"));
      key = key.substr(0, key.find("/threads:"));
      auto it = Meta().find(key);
      if (it == Meta().end()) continue;
      Row row = it->second;
      // Every benchmark here reports in µs. The summary uses CPU time: this 2-core machine is
      // shared with other builds, which inflate wall time but not the CPU time of a
      // single-threaded solve (both columns are in the Google Benchmark output above).
      row.time_us = run.GetAdjustedCPUTime();
      row.wall_us = run.GetAdjustedRealTime();
      for (const auto& [counter_name, counter] : run.counters) row.counters[counter_name] = counter.value;
      Rows()[key] = row;
    }
  }
};

void Register(const std::string& name, const std::string& group, const std::string& set,
              const std::string& mode, benchmark::internal::Benchmark* benchmark) {
  benchmark->Unit(benchmark::kMicrosecond);
  Row meta;
  meta.group = group;
  meta.set = set;
  meta.mode = mode;
  Meta()[name] = meta;
}

// ---- the benchmarks --------------------------------------------------------------------------

void MatVec60(benchmark::State& state) {
  const Eigen::Matrix<double, 60, 60> a = Ctx().offline.hessian;
  Eigen::Matrix<double, 60, 1> x = Ctx().instances.front().solution, y;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    y.noalias() = a * x;
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
}

void MatVec60Map(benchmark::State& state) {
  const auto data = DataDouble();
  Eigen::Matrix<double, 60, 1> x = Ctx().instances.front().solution, y;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    y.noalias() = data.hessian * x;
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
}

void FormLinearTermStandIn(benchmark::State& state) {
  // f = F_x x0 + F_w w_seq = F [x0; w_seq]: 12 states and a 10-stage × 6 disturbance preview.
  Eigen::Matrix<double, 60, 72> gain;
  for (int j = 0; j < 72; ++j) gain.col(j) = Ctx().offline.hessian.col(j % 60) * (1.0 + j);
  Eigen::Matrix<double, 72, 1> z = Eigen::Matrix<double, 72, 1>::LinSpaced(-1.0, 1.0);
  Eigen::Matrix<double, 60, 1> f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(z.data());
    f.noalias() = gain * z;
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
}

void SolveDouble(benchmark::State& state, const QpInstance* qp, int mode) {
  const auto data = DataDouble();
  const BoxQpSettings<double> settings;
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  const Vector shifted = ShiftByOneStage(qp->solution);
  const Vector* warm = mode == 0 ? nullptr : mode == 1 ? &qp->solution : &shifted;
  Vector u;
  SolveInfo info{};
  for (auto _ : state) {
    info = SolveBoxQp<double, 60>(data, qp->linear, qp->lower, qp->upper,
                                  WarmStart<double, 60>(warm != nullptr ? warm->data() : nullptr), settings, *workspace, u);
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
  }
  state.counters["newton"] = info.newton_iterations;
  state.counters["gradient"] = info.gradient_iterations;
  state.counters["bound"] = info.optimality;
  state.counters["err"] = (u - qp->solution).cwiseAbs().maxCoeff();
  state.counters["converged"] = info.status == SolveStatus::kConverged ? 1 : 0;
  int active = 0;
  for (int i = 0; i < 60; ++i) active += (u(i) <= qp->lower(i) || u(i) >= qp->upper(i)) ? 1 : 0;
  state.counters["active"] = active;
}

/// SolveRowsQp on a stored constrained instance (tests/data/qp_rows) with n = 60 and Nc rows:
/// the constrained controllers' QP in U with every row hard, from their scenario runs.
template <int Nc>
void SolveRowsStored(benchmark::State& state, const holdfast::test::RowsQpFile* file) {
  static_assert(Nc > 0);
  const holdfast::qp_data::QpOffline offline = holdfast::qp_data::ComputeOffline(file->hessian);  // M, μ of this H (not timed)
  const Eigen::Matrix<double, Nc, 60, Eigen::RowMajor> g = file->rows;
  const Eigen::Matrix<double, 60, Nc> mg = offline.inverse_hessian * g.transpose();
  const Eigen::Matrix<double, Nc, Nc> gram = g * mg;
  const RowsQpData<double, 60, Nc> data{offline.hessian.data(), offline.inverse_hessian.data(), g.data(), mg.data(), gram.data(),
                                        offline.min_eigenvalue};
  const RowsQpSettings<double> settings;
  auto workspace = std::make_unique<RowsQpWorkspace<double, 60, Nc>>();
  Vector u;
  RowsQpInfo info{};
  for (auto _ : state) {
    info = SolveRowsQp<double, 60, Nc>(data, file->linear.data(), file->lower.data(), file->upper.data(), file->row_lower.data(),
                                       file->row_upper.data(), settings, *workspace, u.data());
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
  }
  state.counters["newton"] = info.iterations;
  state.counters["active"] = info.active;
  state.counters["err"] = (u - file->solution).cwiseAbs().maxCoeff();
  state.counters["converged"] = info.status == SolveStatus::kConverged ? 1 : 0;
}

void SolveRowsNoRows(benchmark::State& state, const QpInstance* qp) {
  const RowsQpData<double, 60, 0> data{Ctx().offline.hessian.data(), Ctx().offline.inverse_hessian.data(), nullptr, nullptr, nullptr,
                                       Ctx().offline.min_eigenvalue};
  const RowsQpSettings<double> settings;
  auto workspace = std::make_unique<RowsQpWorkspace<double, 60, 0>>();
  Vector u;
  RowsQpInfo info{};
  for (auto _ : state) {
    info = SolveRowsQp<double, 60, 0>(data, qp->linear.data(), qp->lower.data(), qp->upper.data(), nullptr, nullptr, settings,
                                      *workspace, u.data());
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
  }
  state.counters["newton"] = info.iterations;
  state.counters["bound"] = info.optimality;
  state.counters["err"] = (u - qp->solution).cwiseAbs().maxCoeff();
  state.counters["converged"] = info.status == SolveStatus::kConverged ? 1 : 0;
}

void SolveFloat(benchmark::State& state, const QpInstance* qp) {
  const auto data = DataFloat();
  const BoxQpSettings<float> settings;
  auto workspace = std::make_unique<BoxQpWorkspace<float, 60>>();
  const Eigen::Matrix<float, 60, 1> f = qp->linear.cast<float>(), lb = qp->lower.cast<float>(),
                                    ub = qp->upper.cast<float>();
  Eigen::Matrix<float, 60, 1> u;
  SolveInfo info{};
  for (auto _ : state) {
    info = SolveBoxQp<float, 60>(data, f, lb, ub, nullptr, settings, *workspace, u);
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
  }
  state.counters["newton"] = info.newton_iterations;
  state.counters["gradient"] = info.gradient_iterations;
  state.counters["bound"] = info.optimality;
  state.counters["err"] = (u.cast<double>() - qp->solution).cwiseAbs().maxCoeff();
  state.counters["converged"] = info.status == SolveStatus::kConverged ? 1 : 0;
}

struct NloptProblem {
  const QpInstance* qp;
  int evaluations = 0;
};

double NloptObjective(unsigned n, const double* x, double* grad, void* data) {
  auto* problem = static_cast<NloptProblem*>(data);
  ++problem->evaluations;
  const Eigen::Map<const Vector> u(x);
  const Vector g = problem->qp->hessian * u + problem->qp->linear;
  if (grad != nullptr) {
    Eigen::Map<Vector> gradient(grad);
    gradient = g;
  }
  (void)n;
  return 0.5 * u.dot(g + problem->qp->linear);  // ½UᵀHU + fᵀU
}

void Nlopt(benchmark::State& state, const QpInstance* qp) {
  const std::vector<double> lb(qp->lower.data(), qp->lower.data() + 60);
  const std::vector<double> ub(qp->upper.data(), qp->upper.data() + 60);
  std::vector<double> x(60);
  double error = 0;
  int evaluations = 0;
  std::string result = "?";
  for (auto _ : state) {
    NloptProblem problem{qp};
    nlopt::opt opt(nlopt::LD_SLSQP, 60);
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_min_objective(NloptObjective, &problem);
    opt.set_ftol_rel(1e-16);
    opt.set_xtol_abs(1e-10);
    opt.set_maxeval(20000);
    for (int i = 0; i < 60; ++i) x[static_cast<std::size_t>(i)] = std::clamp(0.0, lb[static_cast<std::size_t>(i)], ub[static_cast<std::size_t>(i)]);
    double value = 0;
    try {
      const nlopt::result r = opt.optimize(x, value);
      result = r == nlopt::FTOL_REACHED ? "ftol" : r == nlopt::XTOL_REACHED ? "xtol" : "other";
    } catch (const std::exception&) {
      result = "roundoff";  // NLopt throws on ROUNDOFF_LIMITED; x holds the last iterate
    }
    benchmark::DoNotOptimize(x.data());
    evaluations = problem.evaluations;
  }
  for (int i = 0; i < 60; ++i) error = std::max(error, std::abs(x[static_cast<std::size_t>(i)] - qp->solution(i)));
  state.counters["err"] = error;
  state.counters["evaluations"] = evaluations;
  state.SetLabel(result);
}

void TwoThreadsStress(benchmark::State& state) {
  const auto data = DataDouble();
  const BoxQpSettings<double> settings;
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();  // one per thread
  std::vector<const QpInstance*> stress;
  for (const auto& qp : Ctx().instances)
    if (qp.set == "stress") stress.push_back(&qp);
  Vector u;
  double seconds = 0;
  long solves = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    for (const QpInstance* qp : stress) {
      const SolveInfo info = SolveBoxQp<double, 60>(data, qp->linear, qp->lower, qp->upper, nullptr,
                                                    settings, *workspace, u);
      benchmark::DoNotOptimize(info);
      benchmark::DoNotOptimize(u.data());
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    solves += static_cast<long>(stress.size());
  }
  state.counters["us_per_solve"] =
      benchmark::Counter(1e6 * seconds / static_cast<double>(solves > 0 ? solves : 1), benchmark::Counter::kAvgThreads);
}

void AtCaps(benchmark::State& state, bool newton_enabled) {
  const QpInstance* qp = nullptr;
  for (const auto& candidate : Ctx().instances)
    if (candidate.name == "stress_t00.00") qp = &candidate;  // largest active set
  // Unreachable: every cap is hit. Without the rounding term (hessian_norm = 0), so that no
  // certificate can end the search as rounding-dominated (kSolvedInaccurate) either.
  const auto& off = Ctx().offline;
  const auto data = MakeBoxQpData<double, 60>(off.hessian.data(), off.inverse_hessian.data(), off.min_eigenvalue,
                                              off.max_eigenvalue, 0.0);
  BoxQpSettings<double> settings;
  settings.tolerance = 1e-300;
  if (!newton_enabled) {
    settings.max_newton_iterations = 0;
    settings.newton_attempt_period = settings.max_gradient_iterations + 1;  // the gradient method alone
  }
  auto workspace = std::make_unique<BoxQpWorkspace<double, 60>>();
  const Vector shifted = ShiftByOneStage(qp->solution);
  Vector u;
  SolveInfo info{};
  for (auto _ : state) {
    info = SolveBoxQp<double, 60>(data, qp->linear, qp->lower, qp->upper, WarmStart<double, 60>(shifted), settings,
                                  *workspace, u);
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
  }
  state.counters["newton"] = info.newton_iterations;
  state.counters["faces"] = info.face_solves;
  state.counters["gradient"] = info.gradient_iterations;
  state.counters["err"] = (u - qp->solution).cwiseAbs().maxCoeff();
}

// ---- summary ---------------------------------------------------------------------------------

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double Max(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

void PrintSummary() {
  const auto& rows = Rows();
  const auto find = [&](const std::string& key) -> const Row* {
    auto it = rows.find(key);
    return it == rows.end() ? nullptr : &it->second;
  };
  const Row* matvec = find("matvec60");
  const Row* matvec_map = find("matvec60_map");
  const Row* linear = find("form_linear_term_stand_in");
  const double unit = matvec != nullptr ? matvec->time_us : NAN;
  std::printf("\n==== holdfast-bench summary (one run; CPU time per solve, mean over the benchmark's "
              "iterations; mv = mat-vec units) ====\n");
  std::printf("unit: one 60x60 fixed-size mat-vec = %.4f us CPU, %.4f us wall (through Eigen::Map: %.4f us)\n",
              unit, matvec != nullptr ? matvec->wall_us : NAN, matvec_map != nullptr ? matvec_map->time_us : NAN);
  if (linear != nullptr) {
    std::printf("form_linear_term_stand_in (60x72 gain, NOT the generated code): %.4f us = %.2f mat-vecs\n",
                linear->time_us, linear->time_us / unit);
  }
  std::printf("\n%-12s %-8s %-7s | %9s %9s | %8s %8s | %6s %6s | %9s | %6s | %9s\n", "group", "set",
              "mode", "median us", "max us", "med mv", "max mv", "med N", "max G", "max err N",
              "conv", "max/0.2s");
  std::map<std::string, std::vector<double>> solve_median_by_set;  // "set" → cold solve times
  for (const std::string group : {"solve", "solve_float", "rows_nc0", "rows", "nlopt"}) {
    for (const std::string mode : {"cold", "warm", "shifted", "slsqp"}) {
      for (const std::string set : {"pitch", "surge", "stress", "constrained"}) {
        std::vector<double> times, newton, gradient, errors, converged;
        for (const auto& [key, row] : rows) {
          if (row.group != group || row.mode != mode || row.set != set) continue;
          times.push_back(row.time_us);
          const auto counter = [&](const char* name) {
            auto it = row.counters.find(name);
            return it == row.counters.end() ? 0.0 : it->second;
          };
          newton.push_back(counter("newton"));
          gradient.push_back(counter("gradient"));
          errors.push_back(counter("err"));
          converged.push_back(counter("converged"));
        }
        if (times.empty()) continue;
        double num_converged = 0;
        for (double c : converged) num_converged += c;
        std::printf("%-12s %-8s %-7s | %9.3f %9.3f | %8.2f %8.2f | %6.0f %6.0f | %9.2e | %2.0f/%-3zu | %9.2e\n",
                    group.c_str(), set.c_str(), mode.c_str(), Median(times), Max(times),
                    Median(times) / unit, Max(times) / unit, Median(newton), Max(gradient), Max(errors),
                    group == "nlopt" ? NAN : num_converged, times.size(), Max(times) * 1e-6 / 0.2);
        if (group == "solve" && mode == "cold") solve_median_by_set[set] = times;
        if (group == "nlopt") {
          const auto& ours = solve_median_by_set[set];
          if (!ours.empty()) {
            std::printf("%-12s %-8s %-7s | NLopt / holdfast (cold), ratio of medians = %.0fx\n", "ratio",
                        set.c_str(), "", Median(times) / Median(ours));
          }
        }
      }
    }
  }
  for (const std::string set : {"pitch", "surge"}) {
    const auto& ours = solve_median_by_set[set];
    if (!ours.empty() && linear != nullptr) {
      std::printf("thesis %-6s: cold solve median %.2f mv + linear-term stand-in %.2f mv = %.2f mv (target <= 7)\n",
                  set.c_str(), Median(ours) / unit, linear->time_us / unit,
                  (Median(ours) + linear->time_us) / unit);
    }
  }
  {
    // Constrained instances against the box solver at the same active-set size (issue 17:
    // constrained median <= 2x the box-only median at the same active-set size). The box stress
    // instances (the thesis H, n = 60, 1-47 active bounds) give the box solve's cost as a function
    // of its active count; each constrained instance is compared with that cost at its own count
    // (linear between the two box instances around it), and the median and largest of those
    // ratios are printed, with the plain medians over the overlapping range.
    std::vector<std::pair<double, double>> box;  // (active, us), sorted by active
    std::vector<double> rows_times, rows_active, ratios, matched;
    for (const auto& [key, row] : rows) {
      const auto it = row.counters.find("active");
      if (it == row.counters.end()) continue;
      if (row.group == "solve" && row.mode == "cold" && row.set == "stress") box.emplace_back(it->second, row.time_us);
      if (row.group == "rows" && row.set == "constrained") {
        rows_times.push_back(row.time_us);
        rows_active.push_back(it->second);
      }
    }
    std::sort(box.begin(), box.end());
    const auto box_at = [&](double active) {
      if (active <= box.front().first) return box.front().second;
      for (std::size_t k = 1; k < box.size(); ++k) {
        if (active <= box[k].first) {
          const auto& [a0, t0] = box[k - 1];
          const auto& [a1, t1] = box[k];
          return a1 == a0 ? std::max(t0, t1) : t0 + (t1 - t0) * (active - a0) / (a1 - a0);
        }
      }
      return box.back().second;
    };
    if (!rows_active.empty() && box.size() >= 2) {
      for (std::size_t k = 0; k < rows_times.size(); ++k) {
        matched.push_back(box_at(rows_active[k]));
        ratios.push_back(rows_times[k] / matched.back());
      }
      const double low = *std::min_element(rows_active.begin(), rows_active.end());
      const double high = *std::max_element(rows_active.begin(), rows_active.end());
      std::printf("constrained (rows, %zu instances, %.0f-%.0f active, median %.0f): median %.3f us (%.1f mv), max %.3f us (%.1f mv); "
                  "box stress cold at the same active counts (interpolated over %zu instances, %.0f-%.0f active): median %.3f us "
                  "(%.1f mv); ratio per instance: median %.2f, max %.2f\n",
                  rows_times.size(), low, high, Median(rows_active), Median(rows_times), Median(rows_times) / unit, Max(rows_times),
                  Max(rows_times) / unit, box.size(), box.front().first, box.back().first, Median(matched), Median(matched) / unit,
                  Median(ratios), Max(ratios));
    }
  }
  for (const char* key : {"caps/default_caps", "caps/newton_disabled"}) {
    if (const Row* row = find(key)) {
      std::printf("%-22s: %.2f us CPU (%.2f us wall) = %.0f mat-vecs (newton %.0f, face solves %.0f, gradient %.0f) -> %.1f%% of 1 ms\n",
                  key, row->time_us, row->wall_us, row->time_us / unit, row->counters.at("newton"),
                  row->counters.at("faces"), row->counters.at("gradient"), 100.0 * row->wall_us / 1000.0);
    }
  }
  for (const auto& [key, row] : rows) {
    if (row.group != "threads") continue;
    const Row* single = nullptr;
    std::vector<double> cold_stress;
    for (const auto& [k2, r2] : rows)
      if (r2.group == "solve" && r2.mode == "cold" && r2.set == "stress") cold_stress.push_back(r2.time_us);
    (void)single;
    std::printf("two threads, stress cold: %.3f us per solve per thread (single thread mean over the same "
                "instances: %.3f us)\n",
                row.counters.at("us_per_solve"),
                cold_stress.empty() ? NAN : [&] { double s = 0; for (double t : cold_stress) s += t; return s / double(cold_stress.size()); }());
  }
}

}  // namespace

int main(int argc, char** argv) {
  Context& ctx = Ctx();
  ctx.instances = holdfast::qp_data::LoadAllQpInstances(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp");
  if (ctx.instances.size() != 50) {
    std::fprintf(stderr, "holdfast-bench: expected 50 QP instances in %s/qp, found %zu\n",
                 HOLDFAST_TEST_DATA_DIR, ctx.instances.size());
    return 1;
  }
  ctx.offline = holdfast::qp_data::ComputeOffline(ctx.instances.front().hessian);
  for (const auto& entry : std::filesystem::directory_iterator(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp_rows")) {
    if (entry.path().extension() != ".txt") continue;
    ctx.rows_instances.emplace_back(entry.path().stem().string(), holdfast::test::ReadRowsQpFile(entry.path().string()));
  }
  std::sort(ctx.rows_instances.begin(), ctx.rows_instances.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  ctx.hessian_float = ctx.offline.hessian.cast<float>();
  ctx.inverse_float = ctx.offline.inverse_hessian.cast<float>();

  Register("matvec60", "kernel", "", "", benchmark::RegisterBenchmark("matvec60", MatVec60));
  Register("matvec60_map", "kernel", "", "", benchmark::RegisterBenchmark("matvec60_map", MatVec60Map));
  Register("form_linear_term_stand_in", "kernel", "", "",
           benchmark::RegisterBenchmark("form_linear_term_stand_in", FormLinearTermStandIn));
  const char* modes[] = {"cold", "warm", "shifted"};
  for (int mode = 0; mode < 3; ++mode) {
    for (const auto& qp : ctx.instances) {
      const std::string name = std::string("solve/") + modes[mode] + "/" + qp.name;
      Register(name, "solve", qp.set, modes[mode],
               benchmark::RegisterBenchmark(name.c_str(), SolveDouble, &qp, mode));
    }
  }
  for (const auto& qp : ctx.instances) {
    const std::string name = "solve_float/cold/" + qp.name;
    Register(name, "solve_float", qp.set, "cold", benchmark::RegisterBenchmark(name.c_str(), SolveFloat, &qp));
  }
  for (const auto& qp : ctx.instances) {
    const std::string name = "rows_nc0/cold/" + qp.name;
    Register(name, "rows_nc0", qp.set, "cold", benchmark::RegisterBenchmark(name.c_str(), SolveRowsNoRows, &qp));
  }
  for (const auto& file : ctx.rows_instances) {
    if (file.second.hessian.rows() != 60) continue;  // the QPs in U (n = 60), the thesis H
    const std::string name = "rows/cold/" + file.first;
    const auto* f = &file.second;
    if (f->rows.rows() == 10) {
      Register(name, "rows", "constrained", "cold", benchmark::RegisterBenchmark(name.c_str(), SolveRowsStored<10>, f));
    } else if (f->rows.rows() == 20) {
      Register(name, "rows", "constrained", "cold", benchmark::RegisterBenchmark(name.c_str(), SolveRowsStored<20>, f));
    }
  }
  for (const auto& qp : ctx.instances) {
    const std::string name = "nlopt/" + qp.name;
    Register(name, "nlopt", qp.set, "slsqp", benchmark::RegisterBenchmark(name.c_str(), Nlopt, &qp));
  }
  Register("two_threads/stress_cold", "threads", "stress", "cold",
           benchmark::RegisterBenchmark("two_threads/stress_cold", TwoThreadsStress)->Threads(2)->UseRealTime());
  Register("caps/default_caps", "caps", "", "", benchmark::RegisterBenchmark("caps/default_caps", AtCaps, true));
  Register("caps/newton_disabled", "caps", "", "",
           benchmark::RegisterBenchmark("caps/newton_disabled", AtCaps, false));

  std::vector<char*> args(argv, argv + argc);
  bool has_min_time = false;
  for (int i = 1; i < argc; ++i) has_min_time = has_min_time || std::string(argv[i]).rfind("--benchmark_min_time", 0) == 0;
  static char default_min_time[] = "--benchmark_min_time=0.05";
  if (!has_min_time) args.push_back(default_min_time);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  PrintSummary();
  return 0;
}
