// The control task of a station-keeping firmware, reduced to what uses holdfast: one controller
// instance in static memory, one Step() per 0.2 s sample. Here three samples on a fixed pose
// error, printed; exit status 0 when every sample converged within the thrust bounds.
#include <cstdio>

#include "koch2017/koch2017.hpp"

namespace ctl = holdfast::generated::koch2017;

namespace {
ctl::Workspace workspace;  // caller-owned, no heap
}

int main() {
  const ctl::Problem& problem = ctl::problem();
  ctl::StateVector x = ctl::StateVector::Zero();
  x(6) = 0.5;    // 0.5 m north of the station
  x(10) = 0.05;  // 0.05 rad nose up
  const ctl::StateVector reference = ctl::StateVector::Zero();
  const ctl::PreviewMatrix preview = ctl::PreviewMatrix::Zero();
  ctl::Reset(workspace);
  int bad = 0;
  for (int k = 0; k < 3; ++k) {
    ctl::InputVector thrust;
    const auto info = ctl::Step(x, reference, preview, workspace, thrust);
    std::printf("sample %d: %s, thrust [N]", k, holdfast::runtime::ToString(info.status));
    for (int i = 0; i < ctl::kNumInputs; ++i) {
      std::printf(" %.3f", thrust(i));
      bad += !(thrust(i) >= problem.input_lower[i] && thrust(i) <= problem.input_upper[i]);
    }
    std::printf("\n");
    bad += info.status != holdfast::runtime::SolveStatus::kConverged;
  }
  return bad == 0 ? 0 : 1;
}
