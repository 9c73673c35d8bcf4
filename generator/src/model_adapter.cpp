#include "holdfast/gen/model_adapter.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "holdfast/models/registry.hpp"

namespace holdfast::gen {

ModelAdapter FindModel(const std::string& name, double thruster_time_constant) {
  ModelAdapter adapter;
  const bool found = models::VisitModel(name, [&](const auto& model) {
    adapter = MakeModelAdapter(model);
    if (thruster_time_constant > 0.0) adapter = WithThrusterLag(adapter, model, thruster_time_constant);
  });
  if (!found) {
    throw std::invalid_argument(fmt::format("FindModel(): unknown model \"{}\"; known models: {}. Fix: set [model].name "
                                            "to one of them, or register the model in models/registry.hpp.",
                                            name, models::kModelNames));
  }
  return adapter;
}

}  // namespace holdfast::gen
