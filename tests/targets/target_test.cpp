// The target test image: steps a generated controller on the test vectors (vectors.cpp) and
// prints every result bit-exactly, for the host, Cortex-M under qemu-system-arm and ARM Linux
// under qemu-user (docs/targets.md). The same source runs everywhere; targets.py compares each
// target's output with the host's and turns the marker regions into instruction counts.
//
// Built with -DHOLDFAST_CONTROLLER=<name> (e.g. koch2017_float) against the installed package.
// No heap, no exceptions, no stdio: output goes through platform.h.
//
// Output, one line per measured controller step (region k+1 of the icount plugin; region 0 is
// the empty calibration region):
//   step <label> <set> <status> <newton iterations> <gradient iterations> <bound> <thrust 1…6>
// with the bound (SolveInfo::optimality, double) and the thrusts (the controller's Scalar) as
// the hexadecimal bits of their IEEE value. Lines starting with '#' are informational (decimal
// thrusts, stack, sizes) and not compared. Exit status: the number of failed self-checks.
#include <cstdint>
#include <cstring>
#include <limits>

#define HOLDFAST_STRINGIFY2(x) #x
#define HOLDFAST_STRINGIFY(x) HOLDFAST_STRINGIFY2(x)
#include HOLDFAST_STRINGIFY(HOLDFAST_CONTROLLER/HOLDFAST_CONTROLLER.hpp)

#include "estimator_load.hpp"
#include "holdfast_target_vectors.hpp"
#include "line.hpp"
#include "platform.h"

namespace {

namespace ctl = holdfast::generated::HOLDFAST_CONTROLLER;
namespace tv = holdfast::target_vectors;
using holdfast::runtime::SolveStatus;
using holdfast::target_images::Line;
using Scalar = ctl::Scalar;

static_assert(ctl::kNumStates == tv::kNumStates && ctl::kNumInputs == tv::kNumInputs &&
                  ctl::kNumPreviewed * ctl::kHorizon == tv::kPreviewSize,
              "the test vectors are for a controller of the koch2017 dimensions");

/// Self-check of a step against the expected thrust (the double controller on the host, or the
/// exact U* of a stress instance): ‖thrust − expected‖∞ ≤ this step's certified bound + the
/// expected thrust's bound + this allowance [N]. Double: rounding. Float: the float controller
/// solves the QP with float-rounded data, whose solution differs from the double one
/// (docs/targets.md, "Float controller").
constexpr double kDataAllowance = sizeof(Scalar) >= sizeof(double) ? 1e-6 : 0.05;

ctl::Workspace workspace;  // one controller instance, static memory
int failures = 0;
long step_stack = -1;      // the most stack one step used (bare metal)
long capped_recovery_newton = 0;  // most active-set iterations of the recovery recording at the caps (section 3)

void Fail(const char* label, const char* what) {
  Line().Text("FAIL ").Text(label).Text(": ").Text(what).Emit();
  ++failures;
}

struct Inputs {
  ctl::StateVector state;
  ctl::StateVector reference;
  ctl::PreviewMatrix preview;
};

Inputs Load(const tv::Vector& v) {
  Inputs in;
  for (int i = 0; i < tv::kNumStates; ++i) {
    in.state(i) = static_cast<Scalar>(v.state[i]);
    in.reference(i) = static_cast<Scalar>(v.reference[i]);
  }
  for (int i = 0; i < tv::kPreviewSize; ++i) in.preview.data()[i] = static_cast<Scalar>(v.preview[i]);
  return in;
}

/// Prints the step line and the decimal line of one measured step.
void Report(const char* label, const char* set, const holdfast::runtime::StepInfo& info,
            const ctl::InputVector& thrust) {
  Line line;
  line.Text("step ").Text(label).Space().Text(set).Space().Text(holdfast::runtime::ToString(info.status));
  line.Space().Int(info.newton_iterations).Space().Int(info.gradient_iterations).Space().Bits(info.optimality);
  for (int i = 0; i < ctl::kNumInputs; ++i) line.Space().Bits(thrust(i));
  line.Emit();
  Line decimal;
  decimal.Text("# thrust ").Text(label);
  for (int i = 0; i < ctl::kNumInputs; ++i) decimal.Space().Fixed(static_cast<double>(thrust(i)));
  decimal.Text(" bound ").Fixed(info.optimality);
  decimal.Emit();
}

/// Feasibility: finite and within the absolute input bounds (the onboard contract).
void CheckFeasible(const char* label, const ctl::InputVector& thrust) {
  const ctl::Problem& p = ctl::problem();
  for (int i = 0; i < ctl::kNumInputs; ++i) {
    if (!(thrust(i) >= p.input_lower[i] && thrust(i) <= p.input_upper[i])) Fail(label, "thrust outside the bounds or NaN");
  }
}

void CheckExpected(const char* label, const tv::Vector& v, const holdfast::runtime::StepInfo& info,
                   const ctl::InputVector& thrust) {
  double worst = 0.0;
  for (int i = 0; i < ctl::kNumInputs; ++i) {
    const double d = static_cast<double>(thrust(i)) - v.thrust[i];
    worst = d > worst ? d : (-d > worst ? -d : worst);
  }
  if (!(worst <= info.optimality + v.bound + kDataAllowance)) {
    Fail(label, "thrust differs from the expected thrust by more than the certified bounds allow");
  }
}

/// One step of the generated controller, measured.
void NoteStack() {
  const long used = hf_stack_since_mark();
  step_stack = used > step_stack ? used : step_stack;
}

holdfast::runtime::StepInfo MeasuredStep(const Inputs& in, ctl::InputVector& thrust) {
  hf_stack_mark();
  hf_marker_begin();
  const auto info = ctl::Step(in.state, in.reference, in.preview, workspace, thrust);
  hf_marker_end();
  NoteStack();
  return info;
}

/// One step of runtime::MpcStep on a copy of the problem data (the same code as Step, which
/// is a one-line forward to it), measured.
holdfast::runtime::StepInfo MeasuredStep(const ctl::Problem& problem, const Inputs& in, ctl::InputVector& thrust) {
  hf_stack_mark();
  hf_marker_begin();
  const auto info = holdfast::runtime::MpcStep(problem, in.state, in.reference, in.preview, workspace, thrust);
  hf_marker_end();
  NoteStack();
  return info;
}

/// 5. A controller with an estimator: StepWithReadings()'s worst case (estimator_load.hpp) on the
/// recovery recording: every solve at both caps, every call fusing a full sample of readings and
/// replaying the whole history (set cap_estimated); then the estimator's share alone (set
/// estimator: iteration fields = readings fused / time updates replayed, "thrust" = the first
/// entries of the estimate). Each call must reach both bounds.
template <typename D, bool = holdfast::target_images::HasEstimator<D>::value>
struct EstimatorSection {
  static void Run() {}
};

template <typename D>
struct EstimatorSection<D, true> {
  static constexpr int kSamples = 2 * (D::kEstimatorMaxDelay + 1);  // two calls that fill the history
  static_assert(kSamples <= 99, "two-digit labels");
  // Static memory, as the controller's workspace; a class member, not a function-local static
  // (whose guard would need the C++ runtime).
  static inline holdfast::target_images::WorstCaseEstimator<D> worst;

  static void Run() {
    using Worst = holdfast::target_images::WorstCaseEstimator<D>;
    const tv::Vector* first = nullptr;
    int available = 0;
    for (const tv::Vector& v : tv::kVectors) {
      if (v.set != tv::Set::kRecovery) continue;
      if (first == nullptr) first = &v;
      ++available;
    }
    if (first == nullptr || available < kSamples) {
      Fail("estimator", "fewer recovery vectors than worst-case samples");
      return;
    }
    long newton_estimated = 0;
    for (const typename Worst::Pass pass : Worst::kPasses) {
      worst.Reset(workspace, Load(*first).state);
      for (const tv::Vector& v : tv::kVectors) {
        if (v.set != tv::Set::kRecovery || worst.sample() >= kSamples) continue;
        const Inputs in = Load(v);
        const bool at_caps = pass == Worst::Pass::kStepAtCaps;
        char label[32];
        std::strcpy(label, at_caps ? "est_cap_" : "estimator_");
        const std::size_t at = std::strlen(label);
        label[at] = static_cast<char>('0' + worst.sample() / 10);
        label[at + 1] = static_cast<char>('0' + worst.sample() % 10);
        label[at + 2] = '\0';
        holdfast::runtime::EstimatorInfo e;
        ctl::InputVector thrust;
        long stack = -1;
        const auto info = worst.Sample(pass, in.state, in.reference, in.preview, workspace, thrust, e, stack);
        step_stack = stack > step_stack ? stack : step_stack;
        Report(label, Worst::SetName(pass), info, thrust);
        if (worst.missed() != nullptr) Fail(label, worst.missed());
        if (at_caps) {
          CheckFeasible(label, thrust);
          if (info.status != SolveStatus::kMaxIterations) Fail(label, "the forced solve did not run to the caps");
          newton_estimated = info.newton_iterations > newton_estimated ? info.newton_iterations : newton_estimated;
        }
      }
    }
    // The step's share must be as hard as the recording it follows: its active-set iterations
    // reach those of the same recording stepped at the caps on the measured state (section 3).
    Line().Text("# estimated_newton_max ").Int(newton_estimated).Text(" capped_recovery_newton_max ").Int(capped_recovery_newton).Emit();
    if (newton_estimated * 2 < capped_recovery_newton) Fail("estimator", "the worst-case steps are easier than the recording at the caps");
  }
};

const char* SetName(tv::Set set) {
  switch (set) {
    case tv::Set::kStress: return "stress";
    case tv::Set::kRecovery: return "recovery";
    case tv::Set::kPitch: return "pitch";
  }
  return "?";
}

}  // namespace

int main() {
  Line().Text("# controller ").Text(HOLDFAST_STRINGIFY(HOLDFAST_CONTROLLER)).Text(" scalar ")
      .Text(sizeof(Scalar) == 4 ? "float" : "double").Text(" vectors ").Int(tv::kNumVectors).Emit();
  Line().Text("# workspace_bytes ").Int(static_cast<long>(sizeof(ctl::Workspace))).Emit();

  hf_marker_begin();  // region 0: the empty region (marker overhead, subtracted by targets.py)
  hf_marker_end();

  // 1. Every vector with the generated Step: stress cold, the two recordings warm-started.
  ctl::InputVector thrust;
  for (const tv::Vector& v : tv::kVectors) {
    if (!v.continues) ctl::Reset(workspace);
    const auto info = MeasuredStep(Load(v), thrust);
    Report(v.label, SetName(v.set), info, thrust);
    if (info.status == SolveStatus::kInvalidInput) Fail(v.label, "invalid input");
    CheckFeasible(v.label, thrust);
    CheckExpected(v.label, v, info, thrust);
  }

  // 2. runtime::MpcStep on an unmodified copy of the problem gives the same bits as Step.
  {
    const tv::Vector& v = tv::kVectors[0];
    ctl::Reset(workspace);
    ctl::InputVector step_thrust, copy_thrust;
    const auto step_info = ctl::Step(Load(v).state, Load(v).reference, Load(v).preview, workspace, step_thrust);
    ctl::Reset(workspace);
    const ctl::Problem copy = ctl::problem();
    const auto copy_info = MeasuredStep(copy, Load(v), copy_thrust);
    Report("same_code", "check", copy_info, copy_thrust);
    if (std::memcmp(step_thrust.data(), copy_thrust.data(), sizeof(Scalar) * ctl::kNumInputs) != 0 ||
        step_info.newton_iterations != copy_info.newton_iterations ||
        step_info.gradient_iterations != copy_info.gradient_iterations) {
      Fail("same_code", "MpcStep on a copy of problem() differs from Step");
    }
  }

  // 3. The worst case: a tolerance no certificate reaches makes every solve run to both iteration
  //    caps (max_newton_iterations, max_gradient_iterations of the generated problem). Stress
  //    instances cold and the recovery recording warm-started.
  {
    ctl::Problem capped = ctl::problem();
    capped.tolerance = std::numeric_limits<Scalar>::min();
    capped.hessian_norm = Scalar(0);  // no rounding term: no certificate may end the search as rounding-dominated
    char label[48];
    for (const tv::Vector& v : tv::kVectors) {
      if (v.set == tv::Set::kPitch) continue;
      if (!v.continues) ctl::Reset(workspace);
      const auto info = MeasuredStep(capped, Load(v), thrust);
      std::strcpy(label, "cap_");
      std::strncat(label, v.label, sizeof label - 5);
      Report(label, v.set == tv::Set::kStress ? "cap_stress" : "cap_recovery", info, thrust);
      if (v.set == tv::Set::kRecovery && info.newton_iterations > capped_recovery_newton) capped_recovery_newton = info.newton_iterations;
      if (info.status != SolveStatus::kMaxIterations || info.gradient_iterations != capped.max_gradient_iterations) {
        Fail(label, "the forced solve did not run to the gradient cap");
      }
      CheckFeasible(label, thrust);
    }
  }

  // 4. A NaN in the state: invalid input, trim thrust (the onboard contract).
  {
    Inputs in = Load(tv::kVectors[0]);
    in.state(0) = std::numeric_limits<Scalar>::quiet_NaN();
    ctl::Reset(workspace);
    const auto info = MeasuredStep(in, thrust);
    Report("invalid_nan", "check", info, thrust);
    if (info.status != SolveStatus::kInvalidInput) Fail("invalid_nan", "a NaN state was not rejected");
    CheckFeasible("invalid_nan", thrust);
  }

  EstimatorSection<ctl::Descriptor>::Run();

  const long stack = hf_stack_high_water();
  if (stack >= 0) Line().Text("# stack_used_bytes ").Int(stack).Emit();  // whole program
  if (step_stack >= 0) Line().Text("# step_stack_bytes ").Int(step_stack).Emit();  // one step, at most
  Line().Text("# failures ").Int(failures).Emit();
  return failures;
}
