# Generates a controller at the generator's size limit into WORK_DIR, in double and in float, and
# compiles each (-fsyntax-only instantiates every template, so Eigen's static size checks run).
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
file(READ ${SPEC} text)
foreach(scalar double float)
  string(REPLACE "scalar = \"double\"" "scalar = \"${scalar}\"" variant "${text}")
  string(REPLACE "name = \"koch2017_n40\"" "name = \"koch2017_n40_${scalar}\"" variant "${variant}")
  if(scalar STREQUAL "float")
    # cond(H) = 6.3e5 at this size: the generator refuses the float controller (rounding floor
    # 4.6 N > 0.3 N) unless told; what is checked here is that it compiles.
    string(APPEND variant "\n[solver]\naccept_float_rounding = true\n")
  endif()
  file(WRITE ${WORK_DIR}/koch2017_n40_${scalar}.toml "${variant}")
  execute_process(COMMAND ${GENERATOR} --spec ${WORK_DIR}/koch2017_n40_${scalar}.toml --out ${WORK_DIR}/out/koch2017_n40_${scalar}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "holdfast-generate failed at the size limit (${scalar}): ${out}${err}")
  endif()
  message(STATUS "${out}")
  execute_process(COMMAND ${COMPILER} -std=c++17 -fsyntax-only -Wall -Wextra -Werror -I${WORK_DIR}/out -I${RUNTIME_INCLUDE}
                          -isystem ${EIGEN_INCLUDE} ${WORK_DIR}/out/koch2017_n40_${scalar}/koch2017_n40_${scalar}.cpp
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the ${scalar} controller at 240 variables does not compile:\n${err}")
  endif()
endforeach()
message(STATUS "generated_size_limit_compiles: 240 variables, double and float, compile")
