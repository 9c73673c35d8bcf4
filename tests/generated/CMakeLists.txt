holdfast_add_test(holdfast_generated_tests
  SOURCES koch2017_test.cpp move_blocking_test.cpp offset_free_test.cpp step_contract_test.cpp
  LIBS holdfast::koch2017 holdfast::koch2017_float holdfast::koch2017_offset_free holdfast::koch2017_lagged
       holdfast::koch2017_offset_free_lagged holdfast::bluerov2_heavy holdfast::bluerov2_heavy_offset_free
       holdfast::bluerov2_heavy_long holdfast::generator)

# Stale generated code fails CI: regenerate every spec into the build tree and compare bytes.
add_test(NAME generated_up_to_date
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:holdfast-generate> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/regenerated -P ${CMAKE_CURRENT_SOURCE_DIR}/check_up_to_date.cmake)

if(HOLDFAST_COMPILE_CHECKS)
  # The generator's size limit (240 variables) gives code that compiles, in double and float: no
  # fixed-size object in the runtime is larger than Nz elements (box_qp_types.hpp).
  get_target_property(holdfast_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  add_test(NAME generated_size_limit_compiles
    COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:holdfast-generate> -DCOMPILER=${CMAKE_CXX_COMPILER}
            -DSPEC=${CMAKE_CURRENT_SOURCE_DIR}/koch2017_n40.toml -DRUNTIME_INCLUDE=${PROJECT_SOURCE_DIR}/runtime/include
            -DEIGEN_INCLUDE=${holdfast_eigen_include} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/size_limit
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_size_limit.cmake)

  # The workspace layout does not depend on Eigen's vectorisation flags: the generated headers'
  # sizeof checks must hold in each of these builds (x86-64 only: the flags are x86's).
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    set(holdfast_layout_variants "-DEIGEN_DONT_VECTORIZE" "-mavx2 -mfma" "-mavx512f -mfma" "-DEIGEN_MAX_ALIGN_BYTES=0")
    set(holdfast_layout_index 0)
    foreach(variant IN LISTS holdfast_layout_variants)
      separate_arguments(flags UNIX_COMMAND "${variant}")
      set(name holdfast_layout_probe_${holdfast_layout_index})
      add_library(${name} OBJECT layout_probe.cpp)
      target_link_libraries(${name} PRIVATE holdfast::koch2017 holdfast::koch2017_float holdfast::bluerov2_heavy
                            holdfast::koch2017_offset_free_lagged holdfast::warnings)
      target_compile_options(${name} PRIVATE ${flags})
      add_dependencies(holdfast_generated_tests ${name})
      math(EXPR holdfast_layout_index "${holdfast_layout_index} + 1")
    endforeach()

    # A consumer compiling the generated sources with -Wall -Wextra -Werror on an AVX-512 machine
    # (-march=native) gets no warning (GCC 12's false -Wmaybe-uninitialized from its AVX-512
    # intrinsics is silenced in the emitted .cpp, emit.cpp kAvx512WarningGuard). The BlueROV2
    # controller (80 variables) raised about 150 of them before.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_library(holdfast_avx512_consumer_check OBJECT
                  ${PROJECT_SOURCE_DIR}/generated/bluerov2_heavy/bluerov2_heavy.cpp
                  ${PROJECT_SOURCE_DIR}/generated/bluerov2_heavy_arm_envelope/bluerov2_heavy_arm_envelope.cpp)
      target_link_libraries(holdfast_avx512_consumer_check PRIVATE holdfast::runtime)
      target_include_directories(holdfast_avx512_consumer_check PRIVATE ${PROJECT_SOURCE_DIR}/generated)
      target_compile_options(holdfast_avx512_consumer_check PRIVATE -march=skylake-avx512 -Wall -Wextra -Werror)
      add_dependencies(holdfast_generated_tests holdfast_avx512_consumer_check)
    endif()
  endif()

  # The same for a consumer compiling with Clang (whichever clang++ is installed; skipped, not
  # passed, without one): a constrained double, a float estimator and a move-blocked controller
  # (each instantiates the whole box solver).
  find_program(HOLDFAST_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
  add_test(NAME generated_clang_consumer_check
    COMMAND ${CMAKE_COMMAND} "-DCLANG=${HOLDFAST_CLANGXX}" -DGENERATED_DIR=${PROJECT_SOURCE_DIR}/generated
            -DRUNTIME_INCLUDE=${PROJECT_SOURCE_DIR}/runtime/include -DEIGEN_INCLUDE=${holdfast_eigen_include}
            "-DCONTROLLERS=bluerov2_heavy_arm_envelope,koch2017_estimator_float,bluerov2_heavy_long"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_clang_consumer.cmake)
  set_tests_properties(generated_clang_consumer_check PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: no clang")
endif()

# holdfast_add_generated_test(<executable> <folder> <source> <macro> [RELEASE_RUN]): every <folder>/*.toml
# generated at build time with holdfast_add_controller (so the in-project function is tested
# too) and linked into one test executable, which includes <folder>_controllers.hpp (written
# here: the controllers' headers and <macro>(X), X applied to each Descriptor).
function(holdfast_add_generated_test executable folder source macro)
  file(GLOB specs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.toml)
  set(targets "")
  set(includes "")
  set(list "")
  foreach(spec ${specs})
    get_filename_component(name ${spec} NAME_WE)
    holdfast_add_controller(${name} SPEC ${spec})
    list(APPEND targets holdfast::${name})
    string(APPEND includes "#include \"${name}/${name}.hpp\"\n")
    string(APPEND list " X(holdfast::generated::${name}::Descriptor)")
  endforeach()
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${folder}_include/${folder}_controllers.hpp CONTENT
"// Written by tests/generated/CMakeLists.txt from ${folder}/*.toml. DO NOT EDIT.
#pragma once
${includes}
#define ${macro}(X)${list}
" @ONLY)
  holdfast_add_test(${executable} ${ARGN} SOURCES ${source} LIBS ${targets})
  target_include_directories(${executable} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/${folder}_include)
endfunction()

# The size grid (grid_test.cpp) and the generated estimators (estimator_test.cpp).
if(HOLDFAST_GRID_TESTS)
  # RELEASE_RUN: the sanitizer stage leaves the grid out (HOLDFAST_GRID_TESTS=OFF there).
  holdfast_add_generated_test(holdfast_grid_tests grid grid_test.cpp HOLDFAST_GRID_CONTROLLERS RELEASE_RUN)
endif()
holdfast_add_generated_test(holdfast_estimator_tests estimator estimator_test.cpp HOLDFAST_ESTIMATOR_CONTROLLERS)
