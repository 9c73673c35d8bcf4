// holdfast-generate: controller spec (TOML) → fixed-size, allocation-free C++ controller sources.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "holdfast/gen/emit.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/write.hpp"

namespace {

int Run(int argc, char** argv) {
  CLI::App app{"holdfast-generate: generates an embedded C++ MPC controller from a spec file (docs/spec.md)."};
  std::string spec_path, out_folder;
  bool quiet = false;
  app.add_option("--spec", spec_path, "controller spec, TOML (e.g. specs/koch2017.toml)")->required();
  app.add_option("--out", out_folder, "output folder, replaced atomically (e.g. generated/koch2017)")->required();
  app.add_flag("--quiet,-q", quiet, "print nothing on success");
  app.set_version_flag("--version", holdfast::gen::kGeneratorVersion);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const auto spec = holdfast::gen::ParseSpecFile(spec_path);
  const auto controller = holdfast::gen::Generate(spec);
  const auto files = holdfast::gen::EmitController(controller);
  holdfast::gen::WriteFilesAtomically(out_folder, files);
  if (!quiet) {
    const auto& qp = controller.qp;
    const std::size_t workspace = holdfast::gen::ControllerWorkspaceBytes(controller);
    const int nz = qp.num_decision_variables();
    fmt::print("holdfast-generate: {} -> {} ({} variables, trim residual {:.2g}, cond(H) = {:.4g}, workspace {} bytes of RAM)\n",
               spec_path, out_folder, nz, controller.trim.residual, qp.eigenvalue_max / qp.eigenvalue_min, workspace);
    const auto& s = controller.spec;
    fmt::print("holdfast-generate: iteration caps {} active-set{}, {} gradient{}; worst step at the caps about {:.0f} mat-vecs of "
               "{}x{} ({:.3g} flop)\n",
               s.max_newton_iterations, controller.newton_cap_derived ? " (derived: 2 Nz)" : "", s.max_gradient_iterations,
               controller.gradient_cap_derived ? " (derived: 3 sqrt(cond H))" : "", controller.worst_case_matvecs, nz, nz,
               controller.worst_case_matvecs * 2.0 * nz * nz);
    if (!controller.newton_cap_derived && s.max_newton_iterations < nz) {
      // Every add of the dual active set is one iteration: a step whose optimal active set holds
      // more bounds than the cap ends at it (docs/solver.md §4b: 10-34 of 40 recovery steps at
      // N = 20 with the cap 80 of the N = 10 specs).
      fmt::print("holdfast-generate: warning: [solver].max_newton_iterations = {} is below the {} decision variables: a step "
                 "whose optimal active set holds more bounds than that ends at the cap (status max_iterations); leave the "
                 "key out (derived: 2 Nz = {}) or raise it\n",
                 s.max_newton_iterations, nz, 2 * nz);
    }
    if (controller.linear_term_signal_limit < controller.step_signal_limit) {
      fmt::print("holdfast-generate: note: state, reference and preview deviations up to {:.3g} keep the linear term within the "
                 "solver's input limit; a step on larger ones (valid up to {:.0e}) may return invalid_input with the safe thrust "
                 "(the maps of a long horizon are large)\n",
                 controller.linear_term_signal_limit, controller.step_signal_limit);
    }
    // The worst step on a Cortex-M7 at 480 MHz, from the instruction counts of docs/your-vehicle.md
    // (3.3 instructions per multiply-add of a mat-vec at the caps, 0.6-1.0 cycles each, docs/targets.md).
    double instructions = 3.3 * controller.worst_case_matvecs * nz * nz;
    if (controller.constraints) {
      // A constrained step: its rows budget on top (the box solve is its fallback). The dearest rows
      // iteration, a drop from a nearly full working set, measured about 8.3 instructions per entry
      // of the Nzs × (Nzs + Nc) block it rotates on the Cortex-M7 (docs/targets.md: 52 147 at
      // Nzs = 70, Nc = 20); three solves' set-up, two mat-vecs of Nzs² each.
      const double nzs = nz + controller.constraints->num_slacks, nc = controller.constraints->num_rows;
      instructions += s.max_row_iterations * 8.3 * nzs * (nzs + nc) + 3.0 * 2.0 * 3.3 * nzs * nzs;
      fmt::print("holdfast-generate: rows budget {} iterations per step{} (the rows solves together; spent: the box-only solve)\n",
                 s.max_row_iterations, controller.row_budget_derived ? " (derived: Nu·N + Nc)" : "");
    }
    const double fast_s = 0.6 * instructions / 480e6, slow_s = 1.0 * instructions / 480e6;
    fmt::print("holdfast-generate: worst step at the caps on a 480 MHz Cortex-M7: roughly {:.3g}-{:.3g} ms, {:.3g}-{:.3g} % of Ts\n",
               fast_s * 1e3, slow_s * 1e3, 100.0 * fast_s / s.sample_time, 100.0 * slow_s / s.sample_time);
    if (slow_s > s.sample_time) {
      fmt::print("holdfast-generate: warning: at its caps a step may take longer than the sample time on such a target; measure "
                 "it (targets.py count, docs/your-vehicle.md §5) and lower [solver].max_gradient_iterations / "
                 "max_newton_iterations{} (a capped step still returns its best feasible iterate) or the horizon\n",
                 controller.constraints ? " / max_row_iterations" : "");
    }
    if (controller.estimator) {
      const auto& sd = controller.estimator->reference_posterior_std;
      std::string pose;
      for (int i = 0; i < static_cast<int>(controller.model.states.size()); ++i) {
        const auto& state = controller.model.states[static_cast<size_t>(i)];
        if (state.unit == "m" || state.unit == "rad") pose += fmt::format(" {} {:.3g} {}", state.name, sd(i), state.unit);
      }
      const int disturbances = static_cast<int>(sd.size()) - qp.num_states;
      fmt::print("holdfast-generate: estimator on {} states{}, readings up to {} samples old ({:.3g} s); steady-state std with every "
                 "vehicle state read each sample at the reference noise:{}\n",
                 qp.num_states, disturbances > 0 ? fmt::format(" and {} offset-free disturbance states", disturbances) : std::string(),
                 s.estimator_max_delay, s.estimator_max_delay * s.sample_time, pose);
    }
    if (controller.constraints) {
      const auto& rows = *controller.constraints;
      fmt::print("holdfast-generate: {} constraint rows ({} constraints), {} slacks ({} of soft rows)\n", rows.num_rows,
                 s.constraints.size(), rows.num_slacks, rows.num_soft_slacks);
      for (const auto& line : rows.report) fmt::print("holdfast-generate: {}\n", line);
    }
    if (spec.scalar == holdfast::gen::ScalarType::kFloat) {
      fmt::print("holdfast-generate: float rounding floor about {:.3g} input units (tolerance {:.3g}){}\n",
                 controller.float_rounding_floor, s.tolerance,
                 controller.float_rounding_floor > s.tolerance ? ": accepted by [solver].accept_float_rounding" : "");
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "holdfast-generate: error: {}\n", e.what());
    return 1;
  }
}
