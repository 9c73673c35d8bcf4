# doctest suite. One executable per folder; every TEST_CASE is registered with CTest.
include(doctest)

# The compile-only checks (the runtime without exceptions/RTTI, -ffast-math refused, the size
# limit, the workspace layout under four Eigen flag sets) test what the compiler accepts, which a
# sanitizer build does not change: scripts/test's sanitizer stage turns them off.
option(HOLDFAST_COMPILE_CHECKS "Build and register the compile-only checks" ON)
# The size grid (tests/generated/grid: six generated controllers up to 240 variables, the
# costliest executable to compile); scripts/test leaves it out of its sanitizer stage, where it
# would add little: its step code is the one the other tests run under the sanitizers.
option(HOLDFAST_GRID_TESTS "Build and register the generated-controller size grid test" ON)

add_library(holdfast_doctest_main OBJECT support/doctest_main.cpp)
target_link_libraries(holdfast_doctest_main PUBLIC doctest::doctest)

# Every doctest executable, for a build that needs the tests and nothing else (scripts/test's
# sanitizer stage): a test executable it did not build would be registered as *_NOT_BUILT.
add_custom_target(holdfast_test_executables)

# holdfast_add_test(<name> [RELEASE_RUN] SOURCES <files…> LIBS <targets…>)
# Every suite's tests carry the label "sanitized": scripts/test's sanitizer stage runs them as they
# are, and its Release stage then neither builds nor runs them again (holdfast_release_stage
# below). RELEASE_RUN: a suite whose Release run differs (the fuzz suite's full case count) or
# that the sanitizer stage leaves out (the size grid): no label, built and run in both.
function(holdfast_add_test name)
  cmake_parse_arguments(ARG "RELEASE_RUN" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:holdfast_doctest_main>)
  target_link_libraries(${name} PRIVATE doctest::doctest holdfast::warnings ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_compile_definitions(${name} PRIVATE
    HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOLDFAST_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  if(ARG_RELEASE_RUN)
    doctest_discover_tests(${name})
  else()
    doctest_discover_tests(${name} PROPERTIES LABELS sanitized)
    set_property(GLOBAL APPEND PROPERTY HOLDFAST_SANITIZED_SUITES ${name})
  endif()
  add_dependencies(holdfast_test_executables ${name})
endfunction()

foreach(dir models generator runtime generated examples targets fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Every mutation of tests/mutations.toml still applies to the current code (scripts/mutate
# --check: no build); the mutations themselves run in scripts/test's third stage.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME mutations_apply COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/mutate --check)
endif()

# What scripts/test's Release stage builds after its sanitizer stage: every target a plain build
# would build except the suites labelled "sanitized" (already built and run there). So a Release
# build and run cover what the sanitizer stage cannot (the targets under QEMU, the walkthrough,
# Slurm, the compile checks, the size grid, the full fuzz count) without compiling the
# sanitized suites a second time (about a third of the build).
function(holdfast_collect_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    holdfast_collect_targets(${sub} sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL holdfast_add_release_stage)
function(holdfast_add_release_stage)
  holdfast_collect_targets(${PROJECT_SOURCE_DIR} targets)
  get_property(sanitized GLOBAL PROPERTY HOLDFAST_SANITIZED_SUITES)
  add_custom_target(holdfast_release_stage)
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    get_target_property(excluded ${target} EXCLUDE_FROM_ALL)
    # Custom targets count too (the target checks' vectors are two, both in ALL); the one that
    # gathers every suite does not.
    if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|UTILITY)$" AND NOT excluded
       AND NOT target IN_LIST sanitized AND NOT target STREQUAL "holdfast_test_executables"
       AND NOT target STREQUAL "holdfast_release_stage")
      add_dependencies(holdfast_release_stage ${target})
    endif()
  endforeach()
endfunction()
