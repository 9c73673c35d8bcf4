// The closed loop's plant side (closed_loop_plant.hpp) for 8 thrusters.
#include <ctime>

#include "closed_loop_plant.hpp"

namespace holdfast::validation::detail {

template RunResult RunVehicle<8>(const RunSpec&, const VehicleController<8>&);
template std::vector<FailureCapacity> CapacityOfVehicle<8>(const RunSpec&, const VehicleController<8>&);

}  // namespace holdfast::validation::detail
