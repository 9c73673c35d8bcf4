# Benchmarks (Google Benchmark): the onboard box-QP solver on the thesis QP instances, its
# kernels, the worst case at the iteration caps, two concurrent solvers, and an NLopt baseline.
# Optimisation flags are set on this target only (never globally). Run: scripts/bench.
if(NOT TARGET NLopt::nlopt_cxx AND NOT TARGET NLopt::nlopt)
  find_package(NLopt CONFIG REQUIRED)
endif()
if(TARGET NLopt::nlopt_cxx)
  set(holdfast_bench_nlopt NLopt::nlopt_cxx)
else()
  set(holdfast_bench_nlopt NLopt::nlopt)
endif()
find_package(Threads REQUIRED)

add_executable(holdfast-bench bench_box_qp.cpp)
target_link_libraries(holdfast-bench PRIVATE holdfast::runtime holdfast::warnings
  benchmark::benchmark ${holdfast_bench_nlopt} Threads::Threads fmt::fmt)
# tests/support/rows_qp_file.hpp reads the stored constrained instances (tests/data/qp_rows).
target_include_directories(holdfast-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(holdfast-bench PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")
target_compile_definitions(holdfast-bench PRIVATE
  HOLDFAST_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# The generated koch2017 step end to end (forming f + solve), on the instances and closed-loop states.
# The generated sources are compiled into the benchmark itself so they get the same
# -O3 -march=native as the mat-vec unit they are measured in.
add_executable(holdfast-bench-step bench_step.cpp ${PROJECT_SOURCE_DIR}/generated/koch2017/koch2017.cpp)
target_link_libraries(holdfast-bench-step PRIVATE holdfast::runtime holdfast::models holdfast::warnings benchmark::benchmark)
target_include_directories(holdfast-bench-step PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/generated)
target_compile_options(holdfast-bench-step PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")
target_compile_definitions(holdfast-bench-step PRIVATE HOLDFAST_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# The generated koch2017 step in sequence on the recorded closed-loop runs (tests/data/qp_sequences):
# cold vs one workspace across the samples (warm + hot start), docs/solver.md §4a.
add_executable(holdfast-bench-sequence bench_sequence.cpp ${PROJECT_SOURCE_DIR}/generated/koch2017/koch2017.cpp)
target_link_libraries(holdfast-bench-sequence PRIVATE holdfast::runtime holdfast::models holdfast::warnings)
target_include_directories(holdfast-bench-sequence PRIVATE ${PROJECT_SOURCE_DIR}/generated)
target_compile_options(holdfast-bench-sequence PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")

# Cost against the horizon (docs/solver.md §4b): koch2017 and BlueROV2 at N = 10 (checked in) and
# N = 20, 40 and 80 in 10 move blocks (bench/horizon/*.toml, generated into the build tree; the
# BlueROV2's N = 80 one is checked in: specs/bluerov2_heavy_long.toml).
# Every controller's step is compiled with -O3 -march=native, as the mat-vec unit it is measured in:
# the N = 10 sources into the benchmark itself, the build-tree ones through their own libraries.
foreach(name koch2017_n20 koch2017_n40 koch2017_n80_blocked bluerov2_heavy_n20)
  holdfast_add_controller(${name} SPEC ${CMAKE_CURRENT_SOURCE_DIR}/horizon/${name}.toml)
  target_compile_options(holdfast_generated_${name} PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")
endforeach()
add_executable(holdfast-bench-horizon bench_horizon.cpp ${PROJECT_SOURCE_DIR}/generated/koch2017/koch2017.cpp
  ${PROJECT_SOURCE_DIR}/generated/bluerov2_heavy/bluerov2_heavy.cpp
  ${PROJECT_SOURCE_DIR}/generated/bluerov2_heavy_long/bluerov2_heavy_long.cpp)
target_link_libraries(holdfast-bench-horizon PRIVATE holdfast::runtime holdfast::koch2017_n20 holdfast::koch2017_n40
  holdfast::koch2017_n80_blocked holdfast::bluerov2_heavy_n20 holdfast::warnings)
target_include_directories(holdfast-bench-horizon PRIVATE ${PROJECT_SOURCE_DIR}/generated)
target_compile_options(holdfast-bench-horizon PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")

# Records tests/data/qp_sequences: consecutive closed-loop samples of the koch2017 controller's QP
# with their exact solutions (tests/data/qp_sequences/README.md). Run by hand, not by the tests.
add_executable(holdfast-record-qp-sequences record_qp_sequences.cpp ${PROJECT_SOURCE_DIR}/generated/koch2017/koch2017.cpp)
target_link_libraries(holdfast-record-qp-sequences PRIVATE holdfast::runtime holdfast::models holdfast::warnings fmt::fmt)
target_include_directories(holdfast-record-qp-sequences PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/generated)

# The multi-rate estimator (runtime/estimator.hpp) per sample, at the generated estimators' sizes
# (docs/spec.md, [estimator]).
add_executable(holdfast-bench-estimator bench_estimator.cpp)
target_link_libraries(holdfast-bench-estimator PRIVATE holdfast::runtime holdfast::warnings benchmark::benchmark)
target_compile_options(holdfast-bench-estimator PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")
