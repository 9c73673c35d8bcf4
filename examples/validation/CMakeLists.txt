find_package(Threads REQUIRED)
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()
# Desktop closed-loop validation (docs/scenarios.md, docs/validation.md, docs/vehicles.md): any
# generated controller, PILIM and open loop against the nonlinear plant of its vehicle, on
# scenario files. The library is generic; holdfast_add_validation_tool (cmake/holdfastFunctions.cmake)
# writes the controllers' registrations from their Descriptors and builds the tool.
add_library(holdfast_validation STATIC campaign.cpp campaign_file.cpp campaign_report.cpp closed_loop.cpp closed_loop_plant_6.cpp closed_loop_plant_8.cpp report.cpp
            scenario.cpp scenario_file.cpp sensor.cpp)
add_library(holdfast::validation ALIAS holdfast_validation)
target_include_directories(holdfast_validation PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:include/holdfast/validation>)
target_link_libraries(holdfast_validation
  PUBLIC holdfast::models holdfast::runtime holdfast::generator fmt::fmt CLI11::CLI11 tomlplusplus::tomlplusplus Threads::Threads
  PRIVATE $<BUILD_INTERFACE:holdfast::warnings>)
set_target_properties(holdfast_validation PROPERTIES EXPORT_NAME validation)

# The project's own tool: every checked-in controller.
holdfast_add_validation_tool(holdfast-validate CONTROLLERS koch2017 koch2017_offset_free koch2017_lagged
                             koch2017_offset_free_lagged koch2017_float koch2017_estimator
                             koch2017_offset_free_estimator koch2017_estimator_delayed bluerov2_heavy bluerov2_heavy_offset_free
                             bluerov2_heavy_estimator koch2017_pitch_envelope koch2017_depth_ceiling
                             bluerov2_heavy_arm_envelope koch2017_pitch_envelope_float
                             bluerov2_heavy_long)
