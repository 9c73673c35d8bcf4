#include "report.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>

#include "holdfast/gen/spec.hpp"
#include "holdfast/runtime/mpc_step.hpp"
#include "registry.hpp"

namespace holdfast::validation {
namespace {

struct File {
  explicit File(const std::string& path) : handle(std::fopen(path.c_str(), "w")) {
    if (!handle) throw std::runtime_error(fmt::format("cannot write {}. Fix: check --out", path));
  }
  ~File() { std::fclose(handle); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  std::FILE* handle;
};

std::string Optional(const std::optional<double>& v, const char* format = "{:.2f}") {
  return v ? fmt::format(fmt::runtime(format), *v) : "";
}

/// What the thesis reports for a run (section 4.3), or "" where it gives no figure.
std::string ThesisFigure(const RunSpec& s) {
  const bool pitch = s.scenario.name == "pitch";
  const int c = static_cast<int>(std::lround(s.certainty * 100));
  const std::string& label = s.ControllerName();
  if (label == "open_loop") return pitch ? "theta > 40 deg" : "x drifts 20 m";
  if (label == "pilim") return pitch ? "theta 0.2 deg" : "x a few mm";
  if (label == "mpc") {
    if (c == 100) return pitch ? "theta ~0.01 deg (Fig 4.6: 0.015)" : "x a few tenths of a mm";
    if (c == 80) return pitch ? "theta ~ PILIM's (Fig 4.10: 0.2)" : "x ~ PILIM's (Fig 4.21: 2.5 mm)";
    if (c == 0) return pitch ? "theta 5.4 deg, z 2 mm" : "x 3 cm";
    return "";
  }
  return "(beyond the thesis)";
}

/// The thesis's experiments (section 4.2) get the thesis table; every other scenario the table of all six axes.
bool ThesisScenario(const RunSpec& s) { return s.scenario.name == "pitch" || s.scenario.name == "surge"; }

}  // namespace

void WriteRunCsv(const std::string& path, const RunResult& run) {
  File f(path);
  const bool mpc = run.spec.Generated();
  std::string thrusts;
  for (const std::string& name : run.thrust_names) thrusts += name + ",";
  std::fprintf(f.handle, "time_s,u,v,w,p,q,r,x,y,z,phi,theta,psi,%sw1,w2,w3,w4,w5,w6%s\n", thrusts.c_str(),
               mpc ? ",status,newton_iterations,gradient_iterations,optimality_N,solve_us,face_solves,active_bounds,path" : "");
  for (const LogRow& row : run.rows) {
    std::string line = fmt::format("{:.3f}", row.time);
    for (int i = 0; i < 12; ++i) line += fmt::format(",{:.9g}", row.state(i));
    for (Eigen::Index i = 0; i < row.thrust.size(); ++i) line += fmt::format(",{:.9g}", row.thrust(i));
    for (int i = 0; i < 6; ++i) line += fmt::format(",{:.9g}", row.disturbance(i));
    if (mpc && row.sample) {
      line += fmt::format(",{},{},{},{:.3g},{:.2f},{},{},{}", row.sample->status, row.sample->newton_iterations,
                          row.sample->gradient_iterations, row.sample->optimality, row.sample->solve_us, row.sample->face_solves,
                          row.sample->active_bounds, runtime::ToString(static_cast<runtime::StepPath>(row.sample->path)));
    } else if (mpc) {
      line += ",,,,,,,,";
    }
    std::fprintf(f.handle, "%s\n", line.c_str());
  }
}

void WriteConstraintsCsv(const std::string& path, const std::vector<RunResult>& runs) {
  static const char* const kStates[12] = {"u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"};
  std::string text;
  for (const RunResult& r : runs) {
    if (!r.spec.Generated()) continue;
    const gen::ControllerSpec spec = gen::ParseSpecFile(FindController(r.spec.controller.name).spec_path);
    for (const gen::ConstraintSpec& c : spec.constraints) {
      std::string states;
      for (int i = 0; i < 12 && i < c.state_coefficients.size(); ++i) {
        if (c.state_coefficients(i) != 0.0) states += fmt::format("{}{}:{}", states.empty() ? "" : ";", kStates[i], c.state_coefficients(i));
      }
      text += fmt::format("{},{},{},{},{},{},{},{},{}\n", r.spec.Id(), c.name, states, c.input_coefficients.isZero() ? 0 : 1, c.lower,
                          c.upper, c.soft ? 1 : 0, c.first_step, c.last_step);
    }
  }
  if (text.empty()) return;
  File f(path);
  std::fprintf(f.handle, "run,constraint,states,inputs,lower,upper,soft,first_step,last_step\n%s", text.c_str());
}

void WriteSummaryCsv(const std::string& path, const std::vector<RunResult>& runs) {
  File f(path);
  std::fprintf(f.handle,
               "scenario,controller,certainty,peak_abs_theta_deg,peak_abs_x_m,peak_abs_z_m,final_theta_deg,final_x_m,"
               "max_abs_thrust_N,solve_us_median,solve_us_max,invalid_samples,capped_samples,max_newton_iterations,"
               "max_gradient_iterations,rate_limit_N,thruster_lag_s,max_rate_N,final_pose_error\n");
  for (const RunResult& r : runs) {
    const RunMetrics& m = r.metrics;
    const bool mpc = r.spec.Generated();
    std::fprintf(f.handle, "%s\n",
                 fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{},{},{},{},{:g},{:g},{:.9g},{:.3g}",
                             r.spec.scenario.name,
                             r.spec.ControllerName(), mpc ? fmt::format("{:g}", r.spec.certainty) : "",
                             m.peak_abs_theta_deg, m.peak_abs_x_m, m.peak_abs_z_m, m.final_theta_deg, m.final_x_m,
                             m.max_abs_thrust_n, Optional(m.solve_us_median), Optional(m.solve_us_max),
                             mpc ? std::to_string(m.invalid_samples) : "", mpc ? std::to_string(m.capped_samples) : "",
                             mpc ? std::to_string(m.max_newton_iterations) : "",
                             mpc ? std::to_string(m.max_gradient_iterations) : "", r.spec.scenario.rate_limit, r.spec.scenario.thruster_lag,
                             m.max_rate_n, m.final_pose_error)
                     .c_str());
  }
}

void WriteMetricsCsv(const std::string& path, const std::vector<RunResult>& runs) {
  File f(path);
  std::fprintf(f.handle,
               "id,scenario,controller,generated,certainty,peak_abs_x_m,peak_abs_y_m,peak_abs_z_m,peak_abs_phi_deg,"
               "peak_abs_theta_deg,peak_abs_psi_deg,settle_time_s,time_at_bounds_s,max_abs_thrust_N,max_rate_N,"
               "final_pose_error,samples,max_active_bounds,invalid_samples,capped_samples,max_newton_iterations,"
               "max_gradient_iterations,solve_us_median,solve_us_max,solve_cpu_us_max\n");
  for (const RunResult& r : runs) {
    const RunMetrics& m = r.metrics;
    const bool mpc = r.spec.Generated();
    std::fprintf(f.handle, "%s\n",
                 fmt::format("{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{:.9g},{:.9g},{:.3g},{},{},{},{},{},{},{},{},{}",
                             r.spec.Id(), r.spec.scenario.name, r.spec.ControllerName(), mpc ? r.spec.controller.name : "",
                             mpc ? fmt::format("{:g}", r.spec.certainty) : "", m.peak_abs_x_m, m.peak_abs_y_m, m.peak_abs_z_m,
                             m.peak_abs_phi_deg, m.peak_abs_theta_deg, m.peak_abs_psi_deg, m.settle_time_s, m.time_at_bounds_s,
                             m.max_abs_thrust_n, m.max_rate_n, m.final_pose_error, r.samples.size(),
                             mpc ? std::to_string(m.max_active_bounds) : "", mpc ? std::to_string(m.invalid_samples) : "",
                             mpc ? std::to_string(m.capped_samples) : "", mpc ? std::to_string(m.max_newton_iterations) : "",
                             mpc ? std::to_string(m.max_gradient_iterations) : "", Optional(m.solve_us_median),
                             Optional(m.solve_us_max), Optional(m.solve_cpu_us_max))
                     .c_str());
  }
}

namespace {

/// Scenarios beyond the thesis: every pose deviation (roll matters on the BlueROV2), no thesis figures.
std::string AxesTable(const std::vector<RunResult>& runs) {
  std::string out = fmt::format("\n{:<13} {:<16} {:>5} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9} | {:>9} {:>8} {:>8}\n", "scenario",
                                "controller", "c[%]", "|x|max[m]", "|y|max[m]", "|z|max[m]", "|phi|°", "|theta|°", "|psi|°",
                                "|F|max[N]", "solve µs", "max µs");
  out += std::string(128, '-') + "\n";
  for (const RunResult& r : runs) {
    if (ThesisScenario(r.spec)) continue;
    const RunMetrics& m = r.metrics;
    const bool mpc = r.spec.Generated();
    out += fmt::format("{:<13} {:<16} {:>5} | {:>9.3g} {:>9.3g} {:>9.3g} | {:>9.3g} {:>9.3g} {:>9.3g} | {:>9.4g} {:>8} {:>8}\n",
                       r.spec.scenario.name, r.spec.ControllerName(), mpc ? fmt::format("{:g}", r.spec.certainty * 100) : "-",
                       m.peak_abs_x_m, m.peak_abs_y_m, m.peak_abs_z_m, m.peak_abs_phi_deg, m.peak_abs_theta_deg,
                       m.peak_abs_psi_deg, m.max_abs_thrust_n, Optional(m.solve_us_median), Optional(m.solve_us_max));
  }
  return out;
}

}  // namespace

std::string ComparisonTable(const std::vector<RunResult>& runs) {
  if (std::none_of(runs.begin(), runs.end(), [](const RunResult& r) { return ThesisScenario(r.spec); })) return AxesTable(runs);
  std::string out = fmt::format("{:<8} {:<16} {:>5} {:>6} {:>5} | {:>11} {:>11} {:>11} {:>10} {:>10} | {:>8} {:>8} | {}\n",
                                "scenario", "controller", "c[%]", "rate", "lag", "|theta|max°", "|x|max [m]", "|z|max [m]",
                                "|F|max [N]", "|dF|max[N]", "solve µs", "max µs", "thesis");
  out += std::string(150, '-') + "\n";
  bool any_arm = false;
  for (const RunResult& r : runs) {
    if (!ThesisScenario(r.spec)) {
      any_arm = true;
      continue;
    }
    const RunMetrics& m = r.metrics;
    const bool mpc = r.spec.Generated();
    const double rate = r.spec.scenario.rate_limit, lag = r.spec.scenario.thruster_lag;
    const bool thesis_setup = rate == 0.0 && lag == 0.0;
    out += fmt::format("{:<8} {:<16} {:>5} {:>6} {:>5} | {:>11.4g} {:>11.4g} {:>11.4g} {:>10.4g} {:>10.4g} | {:>8} {:>8} | {}\n",
                       r.spec.scenario.name, r.spec.ControllerName(),
                       mpc ? fmt::format("{:g}", r.spec.certainty * 100) : "-",
                       rate > 0 ? fmt::format("{:g}", rate) : "-", lag > 0 ? fmt::format("{:g}", lag) : "-", m.peak_abs_theta_deg,
                       m.peak_abs_x_m, m.peak_abs_z_m, m.max_abs_thrust_n, m.max_rate_n, Optional(m.solve_us_median),
                       Optional(m.solve_us_max), thesis_setup ? ThesisFigure(r.spec) : "(beyond the thesis)");
  }
  if (any_arm) out += AxesTable(runs);
  return out;
}

}  // namespace holdfast::validation
