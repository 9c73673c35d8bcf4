// The closed loop's plant side (closed_loop_plant.hpp) for 6 thrusters.
#include <ctime>

#include "closed_loop_plant.hpp"

namespace holdfast::validation::detail {

double ThreadCpuMicroseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

template RunResult RunVehicle<6>(const RunSpec&, const VehicleController<6>&);
template std::vector<FailureCapacity> CapacityOfVehicle<6>(const RunSpec&, const VehicleController<6>&);

}  // namespace holdfast::validation::detail
