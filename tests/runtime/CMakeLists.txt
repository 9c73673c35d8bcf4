# Runtime (onboard solver) tests: every TEST_CASE registered with CTest.
holdfast_add_test(holdfast_runtime_tests
  SOURCES box_qp_test.cpp box_qp_minimiser_test.cpp box_qp_phases_test.cpp qp_instances_test.cpp invalid_input_test.cpp
          dense_cholesky_test.cpp estimator_test.cpp rows_qp_test.cpp box_qp_hot_start_test.cpp
  LIBS holdfast::runtime fmt::fmt)

# No heap in the solvers and the estimator: an executable of its own, which replaces operator
# new/delete and malloc and force-includes the counter of Eigen's alloca scratch buffers into its
# only translation unit (so no uncounted instantiation of the same template can be linked in).
# RELEASE_RUN: under ASan malloc belongs to the sanitizer's runtime and is not counted, so the
# Release run is the one that counts every allocation.
holdfast_add_test(holdfast_no_allocation_tests RELEASE_RUN
  SOURCES no_allocation_test.cpp
  LIBS holdfast::runtime fmt::fmt)
target_compile_options(holdfast_no_allocation_tests PRIVATE
  "$<$<CXX_COMPILER_ID:GNU,Clang>:SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_alloca_counter.hpp>")

if(HOLDFAST_COMPILE_CHECKS)
  # The onboard rules as a compile check: the runtime headers must build without exceptions and RTTI,
  # with warnings as errors, for both scalars (embedded_compile_check.cpp instantiates them).
  add_library(holdfast_runtime_embedded_check OBJECT embedded_compile_check.cpp)
  target_link_libraries(holdfast_runtime_embedded_check PRIVATE holdfast::runtime holdfast::warnings)
  target_compile_options(holdfast_runtime_embedded_check PRIVATE
    "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-exceptions;-fno-rtti;-Werror;-Wconversion>")
  add_dependencies(holdfast_runtime_tests holdfast_runtime_embedded_check)

  # -ffast-math removes the NaN/Inf guards: the runtime refuses to compile under it.
  get_target_property(holdfast_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  add_test(NAME runtime_rejects_fast_math
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -ffast-math -fsyntax-only -I${PROJECT_SOURCE_DIR}/runtime/include
            -isystem ${holdfast_eigen_include} ${CMAKE_CURRENT_SOURCE_DIR}/fast_math_probe.cpp)
  set_tests_properties(runtime_rejects_fast_math PROPERTIES
    PASS_REGULAR_EXPRESSION "do not compile with -ffast-math or -ffinite-math-only")
endif()
