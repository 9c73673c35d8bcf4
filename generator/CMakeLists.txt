# Host code generator: spec → trim → AD linearisation → ZOH → DARE → condensing → emission.
# NLopt, fmt and toml++ are used only in src/, never in the public headers' API.
add_library(holdfast_generator STATIC
  src/condense.cpp
  src/constraints.cpp
  src/box_qp_offline.cpp
  src/discretize.cpp
  src/emit.cpp
  src/estimator_design.cpp
  src/generate.cpp
  src/model_adapter.cpp
  src/offset_free.cpp
  src/riccati.cpp
  src/sha256.cpp
  src/solver_constants.cpp
  src/spec.cpp
  src/trim.cpp
  src/unconstrained.cpp
  src/vehicle_file.cpp
  src/write.cpp)
add_library(holdfast::generator ALIAS holdfast_generator)
target_include_directories(holdfast_generator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
if(TARGET NLopt::nlopt_cxx)
  set(holdfast_nlopt NLopt::nlopt_cxx)
else()
  set(holdfast_nlopt NLopt::nlopt)
endif()
target_link_libraries(holdfast_generator
  PUBLIC holdfast::models holdfast::runtime Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:holdfast::warnings> fmt::fmt ${holdfast_nlopt} tomlplusplus::tomlplusplus)
target_compile_features(holdfast_generator PUBLIC cxx_std_17)
# Registered vehicle files (models/registry.hpp) are read from the source tree.
set_source_files_properties(src/vehicle_file.cpp PROPERTIES COMPILE_DEFINITIONS HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(holdfast-generate src/main.cpp)
target_link_libraries(holdfast-generate PRIVATE holdfast::generator holdfast::warnings fmt::fmt CLI11::CLI11)
add_executable(holdfast::generate ALIAS holdfast-generate)
set_target_properties(holdfast_generator PROPERTIES EXPORT_NAME generator)
set_target_properties(holdfast-generate PROPERTIES EXPORT_NAME generate)
