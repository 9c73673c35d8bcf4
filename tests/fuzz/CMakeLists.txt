holdfast_add_test(holdfast_fuzz_tests
  SOURCES step_fuzz_test.cpp
  LIBS holdfast::koch2017 holdfast::koch2017_offset_free_lagged)

# libFuzzer target: only with clang (scripts/fuzz configures a clang build with this option).
option(HOLDFAST_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(HOLDFAST_BUILD_FUZZERS)
  add_executable(holdfast_fuzz_step libfuzzer_step.cpp)
  target_link_libraries(holdfast_fuzz_step PRIVATE holdfast::koch2017 holdfast::koch2017_offset_free_lagged holdfast::warnings)
  target_compile_options(holdfast_fuzz_step PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(holdfast_fuzz_step PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
