# Onboard runtime: header-only, no heap, no exceptions, no RTTI. Depends on Eigen only.
add_library(holdfast_runtime INTERFACE)
add_library(holdfast::runtime ALIAS holdfast_runtime)
target_include_directories(holdfast_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(holdfast_runtime INTERFACE Eigen3::Eigen)
target_compile_features(holdfast_runtime INTERFACE cxx_std_17)

# Installed for firmware builds (cmake/holdfastInstall.cmake exports holdfastTargets as holdfast::).
set_target_properties(holdfast_runtime PROPERTIES EXPORT_NAME runtime)
install(TARGETS holdfast_runtime EXPORT holdfastTargets COMPONENT holdfast_runtime)
install(DIRECTORY include/ DESTINATION include COMPONENT holdfast_runtime FILES_MATCHING PATTERN "*.hpp")
