# The target test images, a firmware project of their own: it finds the installed holdfast
# package (find_package(holdfast), CMAKE_PREFIX_PATH=<prefix>) built with the same toolchain.
# Configured and built by targets.py (ctest targets_image_<target>), never by the main build.
#
#   -DHOLDFAST_TARGET=host|m7|m4|armhf|aarch64   -DHOLDFAST_TARGET_CONTROLLERS=koch2017;…
#   -DHOLDFAST_TARGET_VECTORS_DIR=<folder of holdfast_target_vectors.hpp>
#   -DHOLDFAST_TARGET_SCENARIO_CONTROLLERS=koch2017_pitch_envelope;…   (stepped on a recorded run instead:
#   -DHOLDFAST_TARGET_SCENARIO_VECTORS_DIR=<folder of <controller>/holdfast_scenario_vectors.hpp>   constrained controllers)
cmake_minimum_required(VERSION 3.25)
project(holdfast_target_images LANGUAGES C CXX)

set(HOLDFAST_TARGET "host" CACHE STRING "Target name (targets.py)")
set(HOLDFAST_TARGET_CONTROLLERS "koch2017" CACHE STRING "Controllers to build images for")
set(HOLDFAST_TARGET_VECTORS_DIR "" CACHE PATH "Folder of holdfast_target_vectors.hpp")
# Installed controllers stepped on the steps of one of their own runs (scenario_steps.cpp) instead of
# the QP test vectors: the constrained ones, whose solution the box-only vectors do not give.
set(HOLDFAST_TARGET_SCENARIO_CONTROLLERS "" CACHE STRING "Installed controllers with a scenario_steps image")
set(HOLDFAST_TARGET_SCENARIO_VECTORS_DIR "" CACHE PATH "Folder of <controller>/holdfast_scenario_vectors.hpp")
# Any controller (targets.py count): its generated folder and the steps of one of its runs
# (holdfast-validate --target-vectors), instead of the installed controllers and the QP vectors.
set(HOLDFAST_TARGET_CONTROLLER_DIR "" CACHE PATH "A generated controller's folder (holdfast-generate --out)")
set(HOLDFAST_TARGET_SCENARIO_VECTORS "" CACHE FILEPATH "holdfast-validate --target-vectors output")

if(HOLDFAST_TARGET_CONTROLLER_DIR)
  # The runtime is header-only: taken from the host's installed include folder (its package,
  # built for the host's word size, is not one a 32-bit target may load).
  set(HOLDFAST_TARGET_RUNTIME_INCLUDE "" CACHE PATH "include folder of an installed holdfast runtime")
  if(NOT EXISTS ${HOLDFAST_TARGET_RUNTIME_INCLUDE}/holdfast/runtime/mpc_step.hpp)
    message(FATAL_ERROR "HOLDFAST_TARGET_RUNTIME_INCLUDE: no holdfast/runtime/mpc_step.hpp in '${HOLDFAST_TARGET_RUNTIME_INCLUDE}'")
  endif()
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  add_library(holdfast_target_runtime INTERFACE)
  target_include_directories(holdfast_target_runtime INTERFACE ${HOLDFAST_TARGET_RUNTIME_INCLUDE})
  target_link_libraries(holdfast_target_runtime INTERFACE Eigen3::Eigen)
  target_compile_features(holdfast_target_runtime INTERFACE cxx_std_17)
  add_library(holdfast::runtime ALIAS holdfast_target_runtime)
  get_filename_component(name ${HOLDFAST_TARGET_CONTROLLER_DIR} NAME)
  if(NOT EXISTS ${HOLDFAST_TARGET_CONTROLLER_DIR}/CMakeLists.txt OR NOT EXISTS ${HOLDFAST_TARGET_SCENARIO_VECTORS})
    message(FATAL_ERROR "HOLDFAST_TARGET_CONTROLLER_DIR / HOLDFAST_TARGET_SCENARIO_VECTORS: '${HOLDFAST_TARGET_CONTROLLER_DIR}' is "
                        "not a generated folder or '${HOLDFAST_TARGET_SCENARIO_VECTORS}' does not exist")
  endif()
  add_subdirectory(${HOLDFAST_TARGET_CONTROLLER_DIR} ${CMAKE_BINARY_DIR}/controller_${name})
  get_filename_component(vectors_dir ${HOLDFAST_TARGET_SCENARIO_VECTORS} DIRECTORY)
  file(STRINGS ${HOLDFAST_TARGET_CONTROLLER_DIR}/${name}.hpp namespace_line REGEX "^namespace [a-z_:0-9]+ \\{$")
  string(REGEX REPLACE "^namespace ([a-z_:0-9]+) \\{$" "\\1" controller_namespace "${namespace_line}")
  set(HOLDFAST_TARGET_CONTROLLERS "")
  set(HOLDFAST_TARGET_VECTORS_DIR ${vectors_dir})
else()
  if(NOT EXISTS ${HOLDFAST_TARGET_VECTORS_DIR}/holdfast_target_vectors.hpp)
    message(FATAL_ERROR "HOLDFAST_TARGET_VECTORS_DIR: no holdfast_target_vectors.hpp in '${HOLDFAST_TARGET_VECTORS_DIR}'")
  endif()
  foreach(controller ${HOLDFAST_TARGET_SCENARIO_CONTROLLERS})
    if(NOT EXISTS ${HOLDFAST_TARGET_SCENARIO_VECTORS_DIR}/${controller}/holdfast_scenario_vectors.hpp)
      message(FATAL_ERROR "HOLDFAST_TARGET_SCENARIO_VECTORS_DIR: no ${controller}/holdfast_scenario_vectors.hpp in "
                          "'${HOLDFAST_TARGET_SCENARIO_VECTORS_DIR}'")
    endif()
  endforeach()
  find_package(holdfast 0.1 REQUIRED COMPONENTS ${HOLDFAST_TARGET_CONTROLLERS} ${HOLDFAST_TARGET_SCENARIO_CONTROLLERS})
endif()

set(src ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(bare_metal OFF)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(bare_metal ON)
endif()

# Start-up / platform layer, C.
if(bare_metal)
  add_library(holdfast_target_platform OBJECT ${src}/startup_cortex_m.c)
else()
  add_library(holdfast_target_platform OBJECT ${src}/platform_hosted.c)
endif()
target_include_directories(holdfast_target_platform PUBLIC ${src})
target_compile_options(holdfast_target_platform PRIVATE -Wall -Wextra)

# Images are linked by the C driver on every target: no C++ runtime library (libstdc++,
# libsupc++) is needed, so any use of it fails to link. Bare metal: own start-up and linker
# script, newlib-nano for memcpy/memset only. Linux and host: static, non-PIE, so that the
# marker addresses from nm are the ones that run.
function(holdfast_target_image name source controller)
  add_executable(${name} ${source} $<TARGET_OBJECTS:holdfast_target_platform>)
  target_link_libraries(${name} PRIVATE holdfast::${controller})
  target_include_directories(${name} PRIVATE ${src} ${HOLDFAST_TARGET_VECTORS_DIR})
  target_compile_definitions(${name} PRIVATE HOLDFAST_CONTROLLER=${controller})
  target_compile_options(${name} PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Wshadow)
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE C)
  if(bare_metal)
    target_link_options(${name} PRIVATE -nostartfiles -T ${src}/mps2.ld -Wl,-Map=$<TARGET_FILE:${name}>.map)
    set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${src}/mps2.ld)
  else()
    target_link_options(${name} PRIVATE -static -no-pie -Wl,--gc-sections)
    target_link_libraries(${name} PRIVATE m)
  endif()
endfunction()

# The footprint image only where its size means something (bare metal; Linux links static glibc).
foreach(controller ${HOLDFAST_TARGET_CONTROLLERS})
  holdfast_target_image(target_test_${controller} ${src}/target_test.cpp ${controller})
  if(bare_metal)
    holdfast_target_image(footprint_${controller} ${src}/footprint.cpp ${controller})
  endif()
endforeach()

# Installed controllers on their recorded runs (scenario_steps.cpp, its vectors under their name).
if(NOT HOLDFAST_TARGET_CONTROLLER_DIR)
  foreach(controller ${HOLDFAST_TARGET_SCENARIO_CONTROLLERS})
    holdfast_target_image(scenario_steps_${controller} ${src}/scenario_steps.cpp ${controller})
    target_include_directories(scenario_steps_${controller} PRIVATE ${HOLDFAST_TARGET_SCENARIO_VECTORS_DIR}/${controller})
    target_compile_definitions(scenario_steps_${controller} PRIVATE HOLDFAST_DESCRIPTOR=holdfast::generated::${controller}::Descriptor)
    if(bare_metal)
      holdfast_target_image(footprint_${controller} ${src}/footprint.cpp ${controller})
      # newlib's libm: a float controller's rows solver computes its certificate in double
      # (SolveRowsQp: std::sqrt of a double), which a single-precision FPU (Cortex-M4F) runs in
      # software through libm's sqrt. Linked so that the image runs and is counted; the symbol
      # check (targets_symbols_<t>) flags the double helpers in the controller library.
      target_link_libraries(scenario_steps_${controller} PRIVATE m)
      target_link_libraries(footprint_${controller} PRIVATE m)
    endif()
  endforeach()
endif()

if(HOLDFAST_TARGET_CONTROLLER_DIR)
  # scenario_steps.cpp includes holdfast_scenario_vectors.hpp: the vectors file under that name.
  configure_file(${HOLDFAST_TARGET_SCENARIO_VECTORS} ${CMAKE_BINARY_DIR}/scenario_vectors/holdfast_scenario_vectors.hpp COPYONLY)
  set(HOLDFAST_TARGET_VECTORS_DIR ${CMAKE_BINARY_DIR}/scenario_vectors)
  holdfast_target_image(scenario_steps_${name} ${src}/scenario_steps.cpp ${name})
  target_compile_definitions(scenario_steps_${name} PRIVATE HOLDFAST_DESCRIPTOR=${controller_namespace}::Descriptor)
  if(bare_metal)
    holdfast_target_image(footprint_${name} ${src}/footprint.cpp ${name})
  endif()
endif()

# The symbol check's negative test: compiled with the same flags, never linked.
if(NOT HOLDFAST_TARGET_CONTROLLER_DIR)
  add_library(holdfast_heap_probe OBJECT ${src}/heap_probe.cpp)
endif()
