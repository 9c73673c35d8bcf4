#include "holdfast/gen/model_adapter.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "holdfast/gen/vehicle_file.hpp"
#include "holdfast/models/registry.hpp"

namespace holdfast::gen {

ModelAdapter FindModel(const std::string& name, double thruster_time_constant, const std::string& vehicle_file) {
  ModelAdapter adapter;
  const auto adapt = [&](const auto& model) {
    adapter = MakeModelAdapter(model);
    if (thruster_time_constant > 0.0) adapter = WithThrusterLag(adapter, model, thruster_time_constant);
  };
  if (name == kVehicleFileModel) {
    if (vehicle_file.empty()) {
      throw std::invalid_argument("FindModel(): model \"fossen\" needs a vehicle file. Fix: set [model].vehicle to a "
                                  "vehicle file (docs/vehicles.md), e.g. \"../models/vehicles/koch2017.toml\"");
    }
    const VehicleFile file = ReadVehicleFile(vehicle_file);
    const int count = static_cast<int>(file.thrusters.size());
    const bool dispatched = models::DispatchThrusterCount(count, [&](auto size) {
      adapt(models::FossenModel<decltype(size)::value>(ToFossenParameters<decltype(size)::value>(file)));
    });
    if (!dispatched) {
      throw std::invalid_argument(fmt::format("{}: [[thruster]]: {} thrusters; the generic vehicle-file route is compiled "
                                              "for {} thrusters. Fix: add the count to models::DispatchThrusterCount "
                                              "(models/registry.hpp)",
                                              vehicle_file, count, models::kThrusterCounts));
    }
    return adapter;
  }
  const auto load = [](const char* relative_path, auto size) {
    return LoadVehicleFile<decltype(size)::value>(RegisteredVehiclePath(relative_path));
  };
  if (!models::VisitModel(name, adapt, load)) {
    throw std::invalid_argument(fmt::format("FindModel(): unknown model \"{}\"; known models: {}, or \"fossen\" with a "
                                            "vehicle file. Fix: set [model].name to one of them, or register the model "
                                            "in models/registry.hpp.",
                                            name, models::kModelNames));
  }
  return adapter;
}

}  // namespace holdfast::gen
