if(TARGET holdfast_validation)
  holdfast_add_test(holdfast_examples_tests
    SOURCES closed_loop_test.cpp arm_scenario_test.cpp campaign_test.cpp scenario_test.cpp navigation_test.cpp
            constraints_test.cpp
    LIBS holdfast-validate_controllers holdfast::generator fmt::fmt)
endif()

# docs/your-vehicle.md end to end from an installed package, in a temporary folder (its script
# says what it checks); SKIPPED without the cross tools for its Cortex-M7 step.
if(TARGET holdfast-validate)
  add_test(NAME your_vehicle_walkthrough
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/walkthrough_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  # One ctest slot: alone it keeps about one core busy (measured 2026-12-25: 193 s wall, 199 s
  # CPU), so the other tests of the stage run beside it.
  set_tests_properties(your_vehicle_walkthrough PROPERTIES SKIP_RETURN_CODE 77 PROCESSORS 1 TIMEOUT 900)
endif()

# The campaign on a real scheduler: a single-node Slurm brought up in a temporary folder, a
# 4-shard job array and its merge (scripts/campaign_slurm) against the single-process campaign;
# SKIPPED (with the reason) where Slurm is not installed or cannot start.
if(TARGET holdfast-validate)
  add_test(NAME slurm_campaign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign_test.sh $<TARGET_FILE:holdfast-validate> ${PROJECT_SOURCE_DIR})
  set_tests_properties(slurm_campaign PROPERTIES SKIP_RETURN_CODE 77 PROCESSORS 2 TIMEOUT 300)
endif()
