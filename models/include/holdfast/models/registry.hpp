#pragma once
/// @file
/// The models holdfast knows by name. The generator and the examples look a model up here,
/// so a new vehicle is added by writing its header and one line below.
///
/// Two kinds of model:
///   - compiled models (koch2017): VisitModel(name, visitor);
///   - vehicle-file models (bluerov2_heavy): a FossenModel<Nu> whose parameters come from a
///     TOML file in models/vehicles/. models/ reads no files, so these are visited only with a
///     loader, VisitModel(name, visitor, load), where load(path, std::integral_constant<int, Nu>)
///     returns the FossenParameters<Nu> of the file (the generator passes gen::LoadVehicleFile).
///     The thruster count is fixed here because the generator differentiates with a fixed size.

#include <string_view>
#include <type_traits>

#include "holdfast/models/fossen.hpp"
#include "holdfast/models/koch2017.hpp"

namespace holdfast::models {

/// Calls `visitor(model)` with the compiled model registered under `name` and returns true, or
/// returns false when no compiled model has that name (vehicle-file models need a loader).
template <typename Visitor>
bool VisitModel(std::string_view name, Visitor&& visitor) {
  if (name == "koch2017") {
    visitor(Koch2017{});
    return true;
  }
  return false;
}

/// As above, and also the vehicle-file models: their file path is relative to the source tree.
template <typename Visitor, typename Loader>
bool VisitModel(std::string_view name, Visitor&& visitor, Loader&& load) {
  if (VisitModel(name, visitor)) return true;
  if (name == "bluerov2_heavy") {
    visitor(FossenModel<8>(load("models/vehicles/bluerov2_heavy.toml", std::integral_constant<int, 8>{})));
    return true;
  }
  return false;
}

/// Names accepted by VisitModel, for error messages.
inline constexpr const char* kModelNames = "koch2017, bluerov2_heavy";

/// Thruster counts the generic vehicle-file route ([model] name = "fossen", vehicle = "<file>")
/// instantiates FossenModel<Nu> for: calls f(std::integral_constant<int, Nu>{}) and returns
/// true, or returns false for any other count. Each count instantiates the AutoDiff
/// linearisation twice (with and without thruster lag), so the list is kept short.
template <typename Function>
bool DispatchThrusterCount(int count, Function&& f) {
  switch (count) {
    case 6: f(std::integral_constant<int, 6>{}); return true;
    case 8: f(std::integral_constant<int, 8>{}); return true;
    default: return false;
  }
}

/// The thruster counts DispatchThrusterCount accepts, for error messages.
inline constexpr const char* kThrusterCounts = "6 or 8";

}  // namespace holdfast::models
