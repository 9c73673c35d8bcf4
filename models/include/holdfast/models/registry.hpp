#pragma once
/// @file
/// The models holdfast knows by name. The generator and the examples look a model up here,
/// so a new vehicle is added by writing its header and one line below.

#include <string_view>

#include "holdfast/models/koch2017.hpp"

namespace holdfast::models {

/// Calls `visitor(model)` with the model registered under `name` and returns true, or
/// returns false when no model has that name.
template <typename Visitor>
bool VisitModel(std::string_view name, Visitor&& visitor) {
  if (name == "koch2017") {
    visitor(Koch2017{});
    return true;
  }
  return false;
}

/// Names accepted by VisitModel, for error messages.
inline constexpr const char* kModelNames = "koch2017";

}  // namespace holdfast::models
