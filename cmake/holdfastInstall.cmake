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
