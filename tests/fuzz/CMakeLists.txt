set(holdfast_fuzz_controllers holdfast::koch2017 holdfast::koch2017_float holdfast::koch2017_lagged
    holdfast::koch2017_offset_free holdfast::koch2017_offset_free_lagged holdfast::bluerov2_heavy
    holdfast::bluerov2_heavy_offset_free holdfast::bluerov2_heavy_long
    holdfast::koch2017_pitch_envelope holdfast::koch2017_depth_ceiling holdfast::bluerov2_heavy_arm_envelope
    holdfast::koch2017_pitch_envelope_float)
holdfast_add_test(holdfast_fuzz_tests RELEASE_RUN
  SOURCES step_fuzz_test.cpp
  LIBS ${holdfast_fuzz_controllers})
# Share of the seeded cases to run (the sanitizer stage of scripts/test uses 10).
set(HOLDFAST_FUZZ_CASES_PERCENT 100 CACHE STRING "Percentage of the 10^6 seeded fuzz cases the tests run")
if(NOT HOLDFAST_FUZZ_CASES_PERCENT MATCHES "^[1-9][0-9]*$" OR HOLDFAST_FUZZ_CASES_PERCENT GREATER 100000)
  message(FATAL_ERROR "HOLDFAST_FUZZ_CASES_PERCENT = '${HOLDFAST_FUZZ_CASES_PERCENT}': expected a whole percentage 1…100000")
endif()
target_compile_definitions(holdfast_fuzz_tests PRIVATE HOLDFAST_FUZZ_CASES_PERCENT=${HOLDFAST_FUZZ_CASES_PERCENT})

# The long run: 10⁶ seeded cases over the constrained controllers (step_fuzz_long_test.cpp, about
# 4 min of CPU in Release on 2 cores; the every-run executable above has 10⁵ of them). Its own
# executable, so that its ctest entries carry the label "long" (ctest -LE long leaves them out)
# and a timeout of their own. Registered by default in full-count builds only: the sanitizer stage
# of scripts/test (HOLDFAST_FUZZ_CASES_PERCENT=10) runs the every-run share of constrained cases,
# as it leaves out the size grid (HOLDFAST_GRID_TESTS).
if(HOLDFAST_FUZZ_CASES_PERCENT LESS 100)
  set(holdfast_fuzz_long_default OFF)
else()
  set(holdfast_fuzz_long_default ON)
endif()
option(HOLDFAST_FUZZ_LONG_TESTS "Build and register the long fuzz run (10^6 cases on the constrained controllers, label long)"
       ${holdfast_fuzz_long_default})
if(HOLDFAST_FUZZ_LONG_TESTS)
  add_executable(holdfast_fuzz_long_tests step_fuzz_long_test.cpp $<TARGET_OBJECTS:holdfast_doctest_main>)
  target_link_libraries(holdfast_fuzz_long_tests PRIVATE doctest::doctest holdfast::warnings ${holdfast_fuzz_controllers})
  target_compile_definitions(holdfast_fuzz_long_tests PRIVATE HOLDFAST_FUZZ_CASES_PERCENT=${HOLDFAST_FUZZ_CASES_PERCENT})
  doctest_discover_tests(holdfast_fuzz_long_tests PROPERTIES LABELS long TIMEOUT 1200)
  add_dependencies(holdfast_test_executables holdfast_fuzz_long_tests)
endif()

# libFuzzer target: only with clang (scripts/fuzz configures a clang build with this option).
option(HOLDFAST_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(HOLDFAST_BUILD_FUZZERS)
  add_executable(holdfast_fuzz_step libfuzzer_step.cpp)
  target_link_libraries(holdfast_fuzz_step PRIVATE ${holdfast_fuzz_controllers} holdfast::warnings)
  target_compile_options(holdfast_fuzz_step PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(holdfast_fuzz_step PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
