// The target image for any generated controller (targets.py count, docs/your-vehicle.md): steps
// it on the samples of one of its own closed-loop runs (holdfast-validate --target-vectors), in
// order with its warm start, then every tenth of them again with a tolerance no certificate
// reaches (every solve to both iteration caps: the worst case), and prints every step for the
// instruction counts. A controller with an estimator also runs StepWithReadings()'s worst case
// (estimator_load.hpp) on the first 2 (MaxDelay + 1) samples: set cap_estimated, and the
// estimator's share alone, set estimator.
//
// Built with -DHOLDFAST_CONTROLLER=<name> -DHOLDFAST_DESCRIPTOR=<namespace>::Descriptor against the
// installed runtime and the controller's generated folder. No heap, no exceptions, no stdio.
//
// Output: "step <k> <set> <status> <newton> <gradient> <bound bits> <thrust bits…>" per measured
// step (region k+1 of the icount plugin; region 0 is the empty calibration region), as
// target_test.cpp; "# …" lines are information; a step whose thrust is not within the two
// certified bounds of the host's (plus 1e-9 relative) is a FAIL line. Exit status: failures.
#include <cmath>
#include <cstring>
#include <limits>

#define HOLDFAST_STRINGIFY2(x) #x
#define HOLDFAST_STRINGIFY(x) HOLDFAST_STRINGIFY2(x)
#include HOLDFAST_STRINGIFY(HOLDFAST_CONTROLLER/HOLDFAST_CONTROLLER.hpp)

#include "estimator_load.hpp"
#include "holdfast_scenario_vectors.hpp"
#include "line.hpp"
#include "platform.h"

#ifndef HOLDFAST_CAP_STRIDE
#define HOLDFAST_CAP_STRIDE 10
#endif

namespace {

using D = HOLDFAST_DESCRIPTOR;
using Scalar = D::Scalar;
using holdfast::runtime::SolveStatus;
using holdfast::target_images::Line;
namespace sv = holdfast::scenario_vectors;

static_assert(D::kNumStates == sv::kNumStates && D::kNumInputs == sv::kNumInputs &&
                  D::kNumPreviewed * D::kHorizon == sv::kPreviewSize,
              "the scenario vectors are for another controller: rewrite them with holdfast-validate --target-vectors");

D::Workspace workspace;  // one controller instance, static memory (.bss)
int failures = 0;
long step_stack = -1;

void Fail(long k, const char* what) {
  Line().Text("FAIL step ").Int(k).Text(": ").Text(what).Emit();
  ++failures;
}

struct Inputs {
  D::StateVector state;
  D::StateVector reference;
  D::PreviewMatrix preview;
};

Inputs Load(int k) {
  Inputs in;
  const double* a = sv::kArguments[k];
  for (int i = 0; i < D::kNumStates; ++i) {
    in.state(i) = static_cast<Scalar>(a[i]);
    in.reference(i) = static_cast<Scalar>(a[D::kNumStates + i]);
  }
  for (int i = 0; i < sv::kPreviewSize; ++i) in.preview.data()[i] = static_cast<Scalar>(a[2 * D::kNumStates + i]);
  return in;
}

holdfast::runtime::StepInfo MeasuredStep(const D::Problem& problem, const Inputs& in, D::InputVector& thrust) {
  hf_stack_mark();
  hf_marker_begin();
  const auto info = holdfast::runtime::MpcStep(problem, in.state, in.reference, in.preview, workspace, thrust);
  hf_marker_end();
  const long used = hf_stack_since_mark();
  step_stack = used > step_stack ? used : step_stack;
  return info;
}

void Report(long k, const char* set, const holdfast::runtime::StepInfo& info, const D::InputVector& thrust) {
  Line line;
  line.Text("step ").Int(k).Space().Text(set).Space().Text(holdfast::runtime::ToString(info.status)).Space()
      .Int(info.newton_iterations).Space().Int(info.gradient_iterations).Space().Bits(info.optimality);
  for (int i = 0; i < D::kNumInputs; ++i) line.Space().Bits(thrust(i));
  line.Emit();
}

void CheckFeasible(long k, const D::InputVector& thrust) {
  const auto& p = D::problem();
  for (int i = 0; i < D::kNumInputs; ++i) {
    if (!(thrust(i) >= p.input_lower[i] && thrust(i) <= p.input_upper[i])) Fail(k, "thrust outside the bounds or NaN");
  }
}

/// 3. The estimator's worst case, for a controller with one (target_test.cpp, section 5).
template <typename C, bool = holdfast::target_images::HasEstimator<C>::value>
struct EstimatorSection {
  static void Run() {}
};

template <typename C>
struct EstimatorSection<C, true> {
  // Static memory, as the controller's workspace; a class member, not a function-local static
  // (whose guard would need the C++ runtime).
  static inline holdfast::target_images::WorstCaseEstimator<C> worst;

  static void Run() {
    using Worst = holdfast::target_images::WorstCaseEstimator<C>;
    constexpr int kWanted = 2 * (C::kEstimatorMaxDelay + 1);  // two calls that fill the history
    const int samples = kWanted < sv::kNumSteps ? kWanted : sv::kNumSteps;
    if (samples <= C::kEstimatorMaxDelay) {
      Line().Text("FAIL estimator: the run has ").Int(sv::kNumSteps).Text(" steps, the worst case needs ").Int(C::kEstimatorMaxDelay + 1)
          .Text(" (give --target-steps ").Int(kWanted).Text(" or more)").Emit();
      ++failures;
      return;
    }
    for (const typename Worst::Pass pass : Worst::kPasses) {
      worst.Reset(workspace, Load(0).state);
      for (int k = 0; k < samples; ++k) {
        const Inputs in = Load(k);
        holdfast::runtime::EstimatorInfo e;
        typename C::InputVector thrust;
        long stack = -1;
        const auto info = worst.Sample(pass, in.state, in.reference, in.preview, workspace, thrust, e, stack);
        step_stack = stack > step_stack ? stack : step_stack;
        Report(k, Worst::SetName(pass), info, thrust);
        if (worst.missed() != nullptr) Fail(k, worst.missed());
        if (pass == Worst::Pass::kStepAtCaps) CheckFeasible(k, thrust);
      }
    }
  }
};

}  // namespace

int main() {
  Line().Text("# controller ").Text(D::kName).Text(" scalar ").Text(sizeof(Scalar) == 4 ? "float" : "double")
      .Text(" vectors ").Int(sv::kNumSteps).Emit();
  Line().Text("# workspace_bytes ").Int(static_cast<long>(sizeof(D::Workspace))).Emit();
  hf_marker_begin();  // region 0: the empty region (marker overhead, subtracted by targets.py)
  hf_marker_end();

  // 1. The run's steps in order, warm-started as in the run.
  D::InputVector thrust;
  D::Reset(workspace);
  for (int k = 0; k < sv::kNumSteps; ++k) {
    const auto info = MeasuredStep(D::problem(), Load(k), thrust);
    Report(k, "scenario", info, thrust);
    if (info.status == SolveStatus::kInvalidInput) Fail(k, "invalid input");
    CheckFeasible(k, thrust);
    // Both within their certified bound of the same U*: their first moves differ by at most the sum.
    for (int i = 0; i < D::kNumInputs; ++i) {
      const double expected = sv::kThrust[k][i];
      const double allowed = info.optimality + sv::kBound[k] + 1e-9 * (1.0 + std::fabs(expected));
      if (!(std::fabs(static_cast<double>(thrust(i)) - expected) <= allowed)) Fail(k, "thrust differs from the host's by more than both bounds");
    }
  }

  // 2. The worst case: a tolerance no certificate reaches runs every solve to both caps, on every
  //    HOLDFAST_CAP_STRIDE-th step (each one costs the whole cap budget: hundreds of millions of
  //    instructions under QEMU for a large controller).
  D::Problem capped = D::problem();
  capped.tolerance = std::numeric_limits<Scalar>::min();
  capped.hessian_norm = Scalar(0);
  D::Reset(workspace);
  for (int k = 0; k < sv::kNumSteps; k += HOLDFAST_CAP_STRIDE) {
    const auto info = MeasuredStep(capped, Load(k), thrust);
    Report(k, "cap", info, thrust);
    CheckFeasible(k, thrust);
  }

  EstimatorSection<D>::Run();

  const long stack = hf_stack_high_water();
  if (stack >= 0) Line().Text("# stack_used_bytes ").Int(stack).Emit();
  if (step_stack >= 0) Line().Text("# step_stack_bytes ").Int(step_stack).Emit();
  Line().Text("# failures ").Int(failures).Emit();
  return failures;
}
