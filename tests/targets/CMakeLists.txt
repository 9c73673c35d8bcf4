# Onboard-target checks (docs/targets.md). For each target the installed package is built with its
# cmake/toolchains file, the test images are built against it as a firmware project would
# (find_package(holdfast)), run (qemu-system-arm for Cortex-M7/M4, qemu-arm / qemu-aarch64 for
# ARM Linux) and compared bit for bit with the host; plus the symbol check, float vs double, the
# firmware consumer example and the report. Driver: targets.py. Report into docs: scripts/targets.
#
# Tests: targets_package_<t>, targets_image_<t>, targets_symbols_<t>, targets_run_<t>_<controller>
# for t in host m7 m4 armhf aarch64; targets_float_vs_double, targets_consumer, targets_report.
# Constrained controllers (rows) run on the recorded steps of one of their own closed-loop runs
# (holdfast-validate --target-vectors, written by the main build) instead of the QP test vectors:
# scenario_steps.cpp, with the rows solves' worst case (RowsWorstCase there).
# A target whose cross tools are absent gets one targets_<t>_skipped test that says so (SKIPPED).
# targets_clean, the fixture of every test that writes or reads results, empties the results
# folder and starts a new run id first in each ctest invocation: the report reads only this run's
# results, expects every result of each target that started (expected.json: the configured
# targets), and is SKIPPED, not passed, when a target was skipped or not run.

find_package(Python3 COMPONENTS Interpreter)

# Host side, in the main build: the test vectors header and the instruction-count plugin.
add_executable(holdfast-target-vectors vectors.cpp)
target_link_libraries(holdfast-target-vectors PRIVATE holdfast::koch2017 holdfast::models holdfast::warnings)
target_include_directories(holdfast-target-vectors PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set(holdfast_vectors_dir ${CMAKE_CURRENT_BINARY_DIR}/vectors)
file(GLOB holdfast_stress_files ${PROJECT_SOURCE_DIR}/tests/data/qp/stress_*.txt)
add_custom_command(OUTPUT ${holdfast_vectors_dir}/stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${holdfast_vectors_dir}
  COMMAND holdfast-target-vectors ${PROJECT_SOURCE_DIR}/tests/data/qp ${holdfast_vectors_dir}/holdfast_target_vectors.hpp
  COMMAND ${CMAKE_COMMAND} -E touch ${holdfast_vectors_dir}/stamp
  BYPRODUCTS ${holdfast_vectors_dir}/holdfast_target_vectors.hpp
  DEPENDS holdfast-target-vectors ${holdfast_stress_files} ${PROJECT_SOURCE_DIR}/tests/data/qp/index.csv
  COMMENT "Writing the target test vectors")
add_custom_target(holdfast_target_vectors ALL DEPENDS ${holdfast_vectors_dir}/stamp)

# The constrained controllers' recorded runs (the scenario in which their rows decide; 200 samples,
# the whole 40 s run at Ts = 0.2 s), written by holdfast-validate from the main build.
set(holdfast_rows_controllers koch2017_pitch_envelope koch2017_depth_ceiling koch2017_pitch_envelope_float)
set(holdfast_rows_run_koch2017_pitch_envelope pitch_envelope mpc_pitch_envelope)  # scenario, controller label (or name)
set(holdfast_rows_run_koch2017_depth_ceiling depth_ceiling mpc_depth_ceiling)
set(holdfast_rows_run_koch2017_pitch_envelope_float pitch_envelope koch2017_pitch_envelope_float)
set(holdfast_scenario_vectors_dir ${CMAKE_CURRENT_BINARY_DIR}/scenario_vectors)
if(TARGET holdfast-validate)
  set(holdfast_scenario_vector_files "")
  foreach(c ${holdfast_rows_controllers})
    list(GET holdfast_rows_run_${c} 0 scenario)
    list(GET holdfast_rows_run_${c} 1 label)
    set(out ${holdfast_scenario_vectors_dir}/${c}/holdfast_scenario_vectors.hpp)
    add_custom_command(OUTPUT ${out}
      COMMAND holdfast-validate --scenario ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.toml --controller ${label} --certainty 100
              --out ${holdfast_scenario_vectors_dir}/${c}/run --no-plots --target-vectors ${out} --target-steps 200
      DEPENDS holdfast-validate ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.toml
      COMMENT "Recording the ${scenario} run of ${c} for the target checks")
    list(APPEND holdfast_scenario_vector_files ${out})
  endforeach()
  add_custom_target(holdfast_target_scenario_vectors ALL DEPENDS ${holdfast_scenario_vector_files})
  # scripts/targets builds holdfast_target_vectors (and the plugin) before the checks: with it, these.
  add_dependencies(holdfast_target_vectors holdfast_target_scenario_vectors)
else()
  set(holdfast_rows_controllers "")  # no recorded runs without the validation tool (HOLDFAST_BUILD_EXAMPLES)
endif()

add_library(holdfast_icount MODULE icount_plugin.cpp)  # QEMU TCG plugin, loaded by qemu-* (installed: cmake/holdfastInstall.cmake)
target_compile_features(holdfast_icount PRIVATE cxx_std_17)
target_link_libraries(holdfast_icount PRIVATE holdfast::warnings)

if(NOT Python3_Interpreter_FOUND)
  add_test(NAME targets_skipped COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: no python3 (scripts/setup installs it)")
  set_tests_properties(targets_skipped PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
  return()
endif()

set(holdfast_py ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/targets.py)
set(holdfast_work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(holdfast_results ${CMAKE_CURRENT_BINARY_DIR}/results)

# Per target: controllers with a test image, and the tools it needs (scripts/setup --cross).
# The estimator controllers (StepWithReadings' worst case, docs/targets.md) run where their budget
# is stated: double on the M7, float on the M4 (the host runs them as the reference).
set(holdfast_controllers_host koch2017 koch2017_float koch2017_estimator koch2017_estimator_float)
set(holdfast_controllers_m7 koch2017 koch2017_float koch2017_estimator)   # the M7's FPU does double and float
set(holdfast_controllers_m4 koch2017_float koch2017_estimator_float)      # single-precision FPU: float only
set(holdfast_controllers_armhf koch2017 koch2017_float)
set(holdfast_controllers_aarch64 koch2017 koch2017_float)
# The constrained controllers (scenario_steps images): double and float on the M7, float on the M4,
# all of them on the host as the reference.
set(holdfast_scenario_controllers_host ${holdfast_rows_controllers})
set(holdfast_scenario_controllers_m7 ${holdfast_rows_controllers})
set(holdfast_scenario_controllers_m4 "")
if(koch2017_pitch_envelope_float IN_LIST holdfast_rows_controllers)
  set(holdfast_scenario_controllers_m4 koch2017_pitch_envelope_float)
endif()
set(holdfast_scenario_controllers_armhf "")
set(holdfast_scenario_controllers_aarch64 "")
set(holdfast_tools_host "")
set(holdfast_tools_m7 arm-none-eabi-gcc arm-none-eabi-g++ arm-none-eabi-nm arm-none-eabi-size qemu-system-arm)
set(holdfast_tools_m4 ${holdfast_tools_m7})
set(holdfast_tools_armhf arm-linux-gnueabihf-gcc arm-linux-gnueabihf-g++ arm-linux-gnueabihf-nm qemu-arm)
set(holdfast_tools_aarch64 aarch64-linux-gnu-gcc aarch64-linux-gnu-g++ aarch64-linux-gnu-nm qemu-aarch64)

set(holdfast_environment HOLDFAST_CMAKE=${CMAKE_COMMAND})
set(holdfast_result_tests "")  # the report runs after them (DEPENDS: it reports failed runs too)
set(holdfast_expected "")      # expected.json entries, one per target
add_test(NAME targets_clean COMMAND ${holdfast_py} clean --results ${holdfast_results})
set_tests_properties(targets_clean PROPERTIES FIXTURES_SETUP targets_results)
foreach(t host m7 m4 armhf aarch64)
  set(missing "")
  foreach(tool ${holdfast_tools_${t}})
    find_program(HOLDFAST_TOOL_${tool} ${tool})
    if(NOT HOLDFAST_TOOL_${tool})
      list(APPEND missing ${tool})
    endif()
  endforeach()
  if(missing)
    list(JOIN missing " " missing_text)
    add_test(NAME targets_${t}_skipped
             COMMAND ${holdfast_py} skip --tools ${holdfast_tools_${t}}
                     --reason "target ${t}: ${missing_text} not found (scripts/setup --cross installs them)")
    set_tests_properties(targets_${t}_skipped PROPERTIES SKIP_RETURN_CODE 77)
    list(APPEND holdfast_expected "\"${t}\": {\"skipped\": \"${missing_text} not found\"}")
    continue()
  endif()

  set(controllers ${holdfast_controllers_${t}})
  set(scenario_controllers ${holdfast_scenario_controllers_${t}})
  set(all_controllers ${controllers} ${scenario_controllers})
  list(JOIN controllers "," controllers_arg)
  list(JOIN scenario_controllers "," scenario_controllers_arg)
  list(JOIN all_controllers "," all_controllers_arg)
  list(JOIN all_controllers "\", \"" controllers_json)
  list(APPEND holdfast_expected "\"${t}\": {\"controllers\": [\"${controllers_json}\"]}")
  set(work ${holdfast_work}/${t})
  # Only the controllers the target runs are built and installed (install components), to keep
  # the compile time down as controllers are added; `targets.py package --all` builds them all.
  add_test(NAME targets_package_${t}
           COMMAND ${holdfast_py} package --target ${t} --source ${PROJECT_SOURCE_DIR} --build ${work}/package
                   --prefix ${work}/prefix --controllers ${all_controllers_arg} --results ${holdfast_results})
  set_tests_properties(targets_package_${t} PROPERTIES FIXTURES_SETUP targets_package_${t} FIXTURES_REQUIRED targets_results
                       PROCESSORS 2 TIMEOUT 900 ENVIRONMENT "${holdfast_environment}")
  add_test(NAME targets_image_${t}
           COMMAND ${holdfast_py} image --target ${t} --source ${CMAKE_CURRENT_SOURCE_DIR}/firmware
                   --toolchains ${PROJECT_SOURCE_DIR}/cmake/toolchains --build ${work}/images --prefix ${work}/prefix
                   --controllers ${controllers_arg} --vectors ${holdfast_vectors_dir}
                   --scenario-controllers "${scenario_controllers_arg}" --scenario-vectors ${holdfast_scenario_vectors_dir})
  set_tests_properties(targets_image_${t} PROPERTIES FIXTURES_REQUIRED targets_package_${t}
                       FIXTURES_SETUP targets_image_${t} PROCESSORS 2 TIMEOUT 900 ENVIRONMENT "${holdfast_environment}")
  add_test(NAME targets_symbols_${t}
           COMMAND ${holdfast_py} symbols --target ${t} --prefix ${work}/prefix --images ${work}/images
                   --package-build ${work}/package --results ${holdfast_results})
  set_tests_properties(targets_symbols_${t} PROPERTIES FIXTURES_REQUIRED "targets_image_${t};targets_results")
  list(APPEND holdfast_result_tests targets_symbols_${t})
  foreach(c ${all_controllers})
    set(reference "")
    set(image target_test)
    if(c IN_LIST scenario_controllers)
      set(image scenario_steps)  # a recorded run of its own, the rows solves' worst case
    endif()
    set(fixtures targets_image_${t} targets_results)
    if(NOT t STREQUAL "host")
      set(reference --reference ${holdfast_results}/host_${c}.txt)
      list(APPEND fixtures targets_reference_${c})
    endif()
    add_test(NAME targets_run_${t}_${c}
             COMMAND ${holdfast_py} run --target ${t} --controller ${c} --images ${work}/images
                     --plugin $<TARGET_FILE:holdfast_icount> --results ${holdfast_results}
                     --package-build ${work}/package --image ${image} ${reference})
    set_tests_properties(targets_run_${t}_${c} PROPERTIES FIXTURES_REQUIRED "${fixtures}" TIMEOUT 600)
    if(t STREQUAL "host")
      set_tests_properties(targets_run_${t}_${c} PROPERTIES FIXTURES_SETUP targets_reference_${c})
    endif()
    list(APPEND holdfast_result_tests targets_run_${t}_${c})
  endforeach()
endforeach()

if(TEST targets_run_host_koch2017_float)
  add_test(NAME targets_float_vs_double COMMAND ${holdfast_py} float --results ${holdfast_results})
  set_tests_properties(targets_float_vs_double PROPERTIES
                       FIXTURES_REQUIRED "targets_reference_koch2017;targets_reference_koch2017_float;targets_results")
  list(APPEND holdfast_result_tests targets_float_vs_double)
  # A firmware project of its own, against the installed host package.
  add_test(NAME targets_consumer
           COMMAND ${holdfast_py} consumer --source ${PROJECT_SOURCE_DIR}/examples/firmware_consumer
                   --build ${holdfast_work}/consumer --prefix ${holdfast_work}/host/prefix)
  set_tests_properties(targets_consumer PROPERTIES FIXTURES_REQUIRED targets_package_host PROCESSORS 2
                       ENVIRONMENT "${holdfast_environment}")
  # The docs/targets.md table, in the build tree (scripts/targets copies it into docs/), and the
  # acceptance targets: heap/exception symbols, stack, time at the caps, float vs double.
  add_test(NAME targets_report
           COMMAND ${holdfast_py} report --results ${holdfast_results} --expected ${CMAKE_CURRENT_BINARY_DIR}/expected.json
                   --out ${CMAKE_CURRENT_BINARY_DIR}/targets.md --check)
  set_tests_properties(targets_report PROPERTIES DEPENDS "${holdfast_result_tests}" FIXTURES_REQUIRED targets_results
                       SKIP_RETURN_CODE 77)
endif()
list(JOIN holdfast_expected ",\n  " holdfast_expected)
if(TEST targets_float_vs_double)
  set(holdfast_expect_float true)
else()
  set(holdfast_expect_float false)
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/expected.json
     "{\"targets\": {\n  ${holdfast_expected}\n},\n \"float_vs_double\": ${holdfast_expect_float}}\n")
