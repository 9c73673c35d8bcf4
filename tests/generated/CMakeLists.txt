holdfast_add_test(holdfast_generated_tests
  SOURCES koch2017_test.cpp offset_free_test.cpp step_contract_test.cpp
  LIBS holdfast::koch2017 holdfast::koch2017_float holdfast::koch2017_offset_free holdfast::koch2017_lagged
       holdfast::koch2017_offset_free_lagged holdfast::bluerov2_heavy holdfast::bluerov2_heavy_offset_free
       holdfast::generator)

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
  endif()
endif()

# The size grid (grid_test.cpp): every grid/*.toml generated at build time with
# holdfast_add_controller (so the in-project function is tested too), in one test executable.
file(GLOB holdfast_grid_specs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grid/*.toml)
set(holdfast_grid_targets "")
set(holdfast_grid_includes "")
set(holdfast_grid_list "")
foreach(spec ${holdfast_grid_specs})
  get_filename_component(name ${spec} NAME_WE)
  holdfast_add_controller(${name} SPEC ${spec})
  list(APPEND holdfast_grid_targets holdfast::${name})
  string(APPEND holdfast_grid_includes "#include \"${name}/${name}.hpp\"\n")
  string(APPEND holdfast_grid_list " X(holdfast::generated::${name}::Descriptor)")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/grid_include/grid_controllers.hpp CONTENT
"// Written by tests/generated/CMakeLists.txt from grid/*.toml. DO NOT EDIT.
#pragma once
${holdfast_grid_includes}
#define HOLDFAST_GRID_CONTROLLERS(X)${holdfast_grid_list}
" @ONLY)
holdfast_add_test(holdfast_grid_tests SOURCES grid_test.cpp LIBS ${holdfast_grid_targets})
target_include_directories(holdfast_grid_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/grid_include)

# Generated estimators (estimator_test.cpp): every estimator/*.toml generated at build time.
file(GLOB holdfast_estimator_specs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/estimator/*.toml)
set(holdfast_estimator_targets "")
set(holdfast_estimator_includes "")
set(holdfast_estimator_list "")
foreach(spec ${holdfast_estimator_specs})
  get_filename_component(name ${spec} NAME_WE)
  holdfast_add_controller(${name} SPEC ${spec})
  list(APPEND holdfast_estimator_targets holdfast::${name})
  string(APPEND holdfast_estimator_includes "#include \"${name}/${name}.hpp\"\n")
  string(APPEND holdfast_estimator_list " X(holdfast::generated::${name}::Descriptor)")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/estimator_include/estimator_controllers.hpp CONTENT
"// Written by tests/generated/CMakeLists.txt from estimator/*.toml. DO NOT EDIT.
#pragma once
${holdfast_estimator_includes}
#define HOLDFAST_ESTIMATOR_CONTROLLERS(X)${holdfast_estimator_list}
" @ONLY)
holdfast_add_test(holdfast_estimator_tests SOURCES estimator_test.cpp LIBS ${holdfast_estimator_targets})
target_include_directories(holdfast_estimator_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/estimator_include)
