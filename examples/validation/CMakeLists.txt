find_package(Threads REQUIRED)
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()
# Desktop closed-loop validation (docs/validation.md, docs/vehicles.md): the generated koch2017
# and bluerov2_heavy controllers, PILIM and open loop against the nonlinear plants. The
# generator library reads the BlueROV2's vehicle file.
add_library(holdfast_validation STATIC arm_scenario.cpp campaign.cpp campaign_file.cpp campaign_report.cpp closed_loop.cpp
            controllers.cpp report.cpp)
target_include_directories(holdfast_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holdfast_validation
  PUBLIC holdfast::models holdfast::koch2017 holdfast::koch2017_offset_free holdfast::koch2017_lagged
         holdfast::koch2017_offset_free_lagged holdfast::bluerov2_heavy holdfast::bluerov2_heavy_offset_free
         holdfast::generator
  PRIVATE holdfast::warnings fmt::fmt tomlplusplus::tomlplusplus Threads::Threads)

add_executable(holdfast-validate main.cpp)
target_link_libraries(holdfast-validate PRIVATE holdfast_validation holdfast::warnings fmt::fmt CLI11::CLI11)
target_compile_definitions(holdfast-validate PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
