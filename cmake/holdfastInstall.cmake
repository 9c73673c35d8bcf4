# Install and export what firmware needs (docs/targets.md, "Using the package"): the runtime
# headers, every generated controller (header + static library) and holdfastConfig.cmake, so that
#
#   find_package(holdfast 0.1 REQUIRED [COMPONENTS koch2017 …])   # CMAKE_PREFIX_PATH=<prefix>
#   target_link_libraries(firmware PRIVATE holdfast::koch2017)
#
# works with only a C++17 compiler and Eigen (configure with -DHOLDFAST_BUILD_GENERATOR=OFF
# -DHOLDFAST_BUILD_TESTS=OFF -DHOLDFAST_BUILD_EXAMPLES=OFF, and a cmake/toolchains file to
# cross-compile). The generator, models, examples and tests are not installed.
#
# Install components: holdfast_runtime (headers, config files) and one per controller, named as
# the controller, each with its own export file; holdfastConfig.cmake loads the controllers that
# are installed, so `cmake --install <build> --component holdfast_runtime` plus
# `--component koch2017` installs just that controller.
# Included from the top-level CMakeLists.txt after add_subdirectory(generated).
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

set(HOLDFAST_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/holdfast CACHE STRING
    "Where holdfastConfig.cmake is installed, relative to the prefix")

# holdfast::runtime: runtime/CMakeLists.txt puts it in the export set holdfastTargets.
install(EXPORT holdfastTargets NAMESPACE holdfast:: DESTINATION ${HOLDFAST_INSTALL_CMAKEDIR}
        COMPONENT holdfast_runtime)

# Every generated controller: the targets its folder defines, and its headers in include/<name>
# (the INSTALL_INTERFACE of the generated CMakeLists.txt).
get_property(holdfast_generated_dirs DIRECTORY ${PROJECT_SOURCE_DIR}/generated PROPERTY SUBDIRECTORIES)
foreach(dir ${holdfast_generated_dirs})
  get_filename_component(name ${dir} NAME)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  install(TARGETS ${targets} EXPORT holdfast_${name}Targets COMPONENT ${name}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${dir}/ DESTINATION include/${name} COMPONENT ${name} FILES_MATCHING PATTERN "*.hpp")
  install(EXPORT holdfast_${name}Targets NAMESPACE holdfast:: DESTINATION ${HOLDFAST_INSTALL_CMAKEDIR}
          COMPONENT ${name})
endforeach()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/holdfastConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/holdfastConfig.cmake
                              INSTALL_DESTINATION ${HOLDFAST_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/holdfastConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/holdfastConfig.cmake ${PROJECT_BINARY_DIR}/holdfastConfigVersion.cmake
        DESTINATION ${HOLDFAST_INSTALL_CMAKEDIR} COMPONENT holdfast_runtime)

# Host tools (component holdfast_host, when the generator and the examples are built): the
# generator, the validation library and its tool's sources, the models, the scenarios and the
# CMake functions, so that a project of the user's can
#
#   find_package(holdfast 0.1 REQUIRED)                      # CMAKE_PREFIX_PATH=<prefix>
#   holdfast_add_controller(my_rov SPEC my_rov.toml)         # generates at build time
#   holdfast_add_validation_tool(my-rov-validate CONTROLLERS my_rov)
#
# (docs/your-vehicle.md). Called from the top-level CMakeLists.txt after the examples.
function(holdfast_install_host)
  install(FILES ${PROJECT_SOURCE_DIR}/cmake/holdfastFunctions.cmake DESTINATION ${HOLDFAST_INSTALL_CMAKEDIR}
          COMPONENT holdfast_runtime)
  if(NOT TARGET holdfast-generate OR NOT TARGET holdfast_validation)
    return()
  endif()
  install(TARGETS holdfast_models holdfast_generator holdfast-generate holdfast_validation EXPORT holdfastHostTargets
          COMPONENT holdfast_host ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT holdfastHostTargets NAMESPACE holdfast:: DESTINATION ${HOLDFAST_INSTALL_CMAKEDIR} COMPONENT holdfast_host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/include/ ${PROJECT_SOURCE_DIR}/generator/include/ DESTINATION include
          COMPONENT holdfast_host FILES_MATCHING PATTERN "*.hpp")
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/validation/ DESTINATION include/holdfast/validation COMPONENT holdfast_host
          FILES_MATCHING PATTERN "*.hpp")
  install(FILES ${PROJECT_SOURCE_DIR}/examples/validation/main.cpp DESTINATION ${CMAKE_INSTALL_DATADIR}/holdfast/validation
          COMPONENT holdfast_host)
  install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_validation.py DESTINATION ${CMAKE_INSTALL_DATADIR}/holdfast
          COMPONENT holdfast_host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/holdfast/scenarios COMPONENT holdfast_host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/vehicles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/holdfast/vehicles COMPONENT holdfast_host)
  # Target images for any controller (targets.py count): the driver, the firmware project, the
  # start-up code, the toolchain files and the QEMU instruction-count plugin.
  set(targets ${PROJECT_SOURCE_DIR}/tests/targets)
  set(share_targets ${CMAKE_INSTALL_DATADIR}/holdfast/targets)
  install(FILES ${targets}/targets.py ${targets}/scenario_steps.cpp ${targets}/footprint.cpp ${targets}/line.hpp ${targets}/estimator_load.hpp
                ${targets}/platform.h ${targets}/platform_hosted.c ${targets}/startup_cortex_m.c ${targets}/mps2.ld
          DESTINATION ${share_targets} COMPONENT holdfast_host)
  install(FILES ${targets}/firmware/CMakeLists.txt DESTINATION ${share_targets}/firmware COMPONENT holdfast_host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/cmake/toolchains/ DESTINATION ${share_targets}/toolchains COMPONENT holdfast_host)
  if(NOT TARGET holdfast_icount)
    add_library(holdfast_icount MODULE ${targets}/icount_plugin.cpp)  # QEMU TCG plugin, loaded by qemu-*
    target_compile_features(holdfast_icount PRIVATE cxx_std_17)
    target_link_libraries(holdfast_icount PRIVATE holdfast::warnings)
  endif()
  install(TARGETS holdfast_icount LIBRARY DESTINATION ${share_targets} COMPONENT holdfast_host)
endfunction()
