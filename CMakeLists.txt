cmake_minimum_required(VERSION 3.25)
project(holdfast VERSION 0.1.0 LANGUAGES CXX)

# holdfast: a CasADi-free generator of embedded C++ MPC controllers for station keeping.
# Folder dependencies run one way (docs: README "Folder map"):
#   runtime <- generated <- examples, bench;  generator -> models, runtime;  tests -> anything.

option(HOLDFAST_BUILD_GENERATOR "Build the host code generator (needs NLopt, fmt, toml++, CLI11)" ON)
option(HOLDFAST_BUILD_TESTS "Build the doctest suite" ${PROJECT_IS_TOP_LEVEL})
option(HOLDFAST_BUILD_EXAMPLES "Build the desktop examples and validation" ${PROJECT_IS_TOP_LEVEL})
option(HOLDFAST_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(HOLDFAST_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warning flags live on a target, never in global flags.
add_library(holdfast_warnings INTERFACE)
add_library(holdfast::warnings ALIAS holdfast_warnings)
target_compile_options(holdfast_warnings INTERFACE
  "$<$<CXX_COMPILER_ID:GNU,Clang>:-Wall;-Wextra;-Wpedantic;-Wshadow>"
  "$<$<BOOL:${HOLDFAST_WARNINGS_AS_ERRORS}>:-Werror>")

# holdfast_add_controller / holdfast_add_validation_tool (docs/your-vehicle.md), and what they use here.
include(cmake/holdfastFunctions.cmake)
set(HOLDFAST_SCENARIOS_DIR ${PROJECT_SOURCE_DIR}/scenarios)
set(HOLDFAST_PLOT_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/plot_validation.py)
set(HOLDFAST_VALIDATION_MAIN ${PROJECT_SOURCE_DIR}/examples/validation/main.cpp)

add_subdirectory(runtime)     # holdfast_runtime  INTERFACE (Eigen only)
add_subdirectory(models)      # holdfast_models   INTERFACE (Eigen only)
add_subdirectory(generated)   # holdfast_generated_<controller>, links runtime only
include(cmake/holdfastInstall.cmake)  # install/export runtime + controllers (find_package(holdfast))

if(HOLDFAST_BUILD_GENERATOR)
  find_package(fmt REQUIRED)
  find_package(NLopt CONFIG REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  add_subdirectory(generator)
endif()

if(HOLDFAST_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(HOLDFAST_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(HOLDFAST_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_subdirectory(tests)
endif()

holdfast_install_host()  # generator, validation, target images, CMake functions (find_package(holdfast) on the host)
