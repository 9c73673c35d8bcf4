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
  benchmark::benchmark ${holdfast_bench_nlopt} Threads::Threads)
target_compile_options(holdfast-bench PRIVATE "$<$<CXX_COMPILER_ID:GNU,Clang>:-O3;-march=native>")
target_compile_definitions(holdfast-bench PRIVATE
  HOLDFAST_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
