if(TARGET holdfast_validation)
  holdfast_add_test(holdfast_examples_tests
    SOURCES closed_loop_test.cpp arm_scenario_test.cpp campaign_test.cpp
    LIBS holdfast-validate_controllers holdfast::generator)
endif()
