# Vehicle models: physics only, header-only, scalar-templated. Depends on Eigen only.
add_library(holdfast_models INTERFACE)
add_library(holdfast::models ALIAS holdfast_models)
target_include_directories(holdfast_models INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(holdfast_models INTERFACE Eigen3::Eigen)
target_compile_features(holdfast_models INTERFACE cxx_std_17)
set_target_properties(holdfast_models PROPERTIES EXPORT_NAME models)
