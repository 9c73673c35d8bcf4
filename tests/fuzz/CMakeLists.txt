set(holdfast_fuzz_controllers holdfast::koch2017 holdfast::koch2017_float holdfast::koch2017_lagged
    holdfast::koch2017_offset_free holdfast::koch2017_offset_free_lagged holdfast::bluerov2_heavy
    holdfast::bluerov2_heavy_offset_free)
holdfast_add_test(holdfast_fuzz_tests
  SOURCES step_fuzz_test.cpp
  LIBS ${holdfast_fuzz_controllers})
# Share of the 10⁶ seeded cases to run (the sanitizer stage of scripts/test uses 10).
set(HOLDFAST_FUZZ_CASES_PERCENT 100 CACHE STRING "Percentage of the 10^6 seeded fuzz cases the tests run")
if(NOT HOLDFAST_FUZZ_CASES_PERCENT MATCHES "^[1-9][0-9]*$" OR HOLDFAST_FUZZ_CASES_PERCENT GREATER 100000)
  message(FATAL_ERROR "HOLDFAST_FUZZ_CASES_PERCENT = '${HOLDFAST_FUZZ_CASES_PERCENT}': expected a whole percentage 1…100000")
endif()
target_compile_definitions(holdfast_fuzz_tests PRIVATE HOLDFAST_FUZZ_CASES_PERCENT=${HOLDFAST_FUZZ_CASES_PERCENT})

# libFuzzer target: only with clang (scripts/fuzz configures a clang build with this option).
option(HOLDFAST_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(HOLDFAST_BUILD_FUZZERS)
  add_executable(holdfast_fuzz_step libfuzzer_step.cpp)
  target_link_libraries(holdfast_fuzz_step PRIVATE ${holdfast_fuzz_controllers} holdfast::warnings)
  target_compile_options(holdfast_fuzz_step PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(holdfast_fuzz_step PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
