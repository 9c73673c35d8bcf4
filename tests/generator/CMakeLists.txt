holdfast_add_test(holdfast_generator_tests
  SOURCES condense_test.cpp discretize_test.cpp linearize_test.cpp riccati_test.cpp spec_errors_test.cpp estimator_design_test.cpp trim_emit_test.cpp vehicle_file_test.cpp
          constraints_test.cpp box_qp_offline_test.cpp
  LIBS holdfast::generator)
