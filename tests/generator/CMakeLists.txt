holdfast_add_test(holdfast_generator_tests
  SOURCES condense_test.cpp discretize_test.cpp linearize_test.cpp riccati_test.cpp spec_errors_test.cpp estimator_design_test.cpp trim_emit_test.cpp vehicle_file_test.cpp
          constraints_test.cpp box_qp_offline_test.cpp
  LIBS holdfast::generator)

# A spec whose explicit Newton cap is below Nz gets a warning naming the key and the fix.
add_test(NAME generator_warns_low_newton_cap
  COMMAND holdfast-generate --spec ${CMAKE_CURRENT_SOURCE_DIR}/low_newton_cap.toml --out ${CMAKE_CURRENT_BINARY_DIR}/low_newton_cap)
set_tests_properties(generator_warns_low_newton_cap PROPERTIES
  PASS_REGULAR_EXPRESSION "warning: \\[solver\\]\\.max_newton_iterations = 80 is below the 120 decision variables")
