// The footprint image: the least firmware that runs a generated controller (one instance, one
// step on inputs from memory), so that its flash and RAM are the controller's plus a few hundred
// bytes of start-up code (docs/targets.md). Built like target_test.cpp.
#define HOLDFAST_STRINGIFY2(x) #x
#define HOLDFAST_STRINGIFY(x) HOLDFAST_STRINGIFY2(x)
#include HOLDFAST_STRINGIFY(HOLDFAST_CONTROLLER/HOLDFAST_CONTROLLER.hpp)

namespace ctl = holdfast::generated::HOLDFAST_CONTROLLER;

namespace {
ctl::Workspace workspace;
volatile ctl::Scalar measured[ctl::kNumStates];  // written by the sensor fusion, here never
volatile ctl::Scalar command[ctl::kNumInputs];   // read by the thruster driver
}  // namespace

int main() {
  ctl::StateVector x;
  for (int i = 0; i < ctl::kNumStates; ++i) x(i) = measured[i];
  const ctl::StateVector reference = Eigen::Map<const ctl::StateVector>(ctl::problem().operating_state);
  const ctl::PreviewMatrix preview = ctl::PreviewMatrix::Zero();
  ctl::InputVector thrust;
  const auto info = ctl::Step(x, reference, preview, workspace, thrust);
  for (int i = 0; i < ctl::kNumInputs; ++i) command[i] = thrust(i);
  return info.status == holdfast::runtime::SolveStatus::kInvalidInput ? 1 : 0;
}
