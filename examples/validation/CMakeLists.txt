if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()
# Desktop closed-loop validation (docs/validation.md): the generated koch2017 controller,
# PILIM and open loop against the nonlinear plant.
add_library(holdfast_validation STATIC closed_loop.cpp controllers.cpp report.cpp)
target_include_directories(holdfast_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holdfast_validation PUBLIC holdfast::models holdfast::koch2017 holdfast::koch2017_offset_free holdfast::koch2017_lagged holdfast::koch2017_offset_free_lagged PRIVATE holdfast::warnings fmt::fmt)

add_executable(holdfast-validate main.cpp)
target_link_libraries(holdfast-validate PRIVATE holdfast_validation holdfast::warnings fmt::fmt CLI11::CLI11)
target_compile_definitions(holdfast-validate PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
