#include "holdfast/gen/model_adapter.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "holdfast/models/registry.hpp"

namespace holdfast::gen {

ModelAdapter FindModel(const std::string& name) {
  ModelAdapter adapter;
  const bool found = models::VisitModel(name, [&](const auto& model) { adapter = MakeModelAdapter(model); });
  if (!found) {
    throw std::invalid_argument(fmt::format("FindModel(): unknown model \"{}\"; known models: {}. Fix: set [model].name "
                                            "to one of them, or register the model in models/registry.hpp.",
                                            name, models::kModelNames));
  }
  return adapter;
}

}  // namespace holdfast::gen
