# A consumer building the checked-in controllers with Clang and -Wall -Wextra -Werror -march=native
# gets no warning (issue 18: Clang 14's -Wbitwise-instead-of-logical on the runtime's branch-free
# bool tests was one). -fsyntax-only instantiates every template, which is where the runtime's
# code is. Skipped (ctest SKIP_REGULAR_EXPRESSION) when no clang++ is installed.
if(NOT CLANG OR NOT EXISTS "${CLANG}")
  message("generated_clang_consumer_check: skipped: no clang++ on this machine (apt-get install clang)")
  return()
endif()
string(REPLACE "," ";" controllers "${CONTROLLERS}")
foreach(c IN LISTS controllers)
  execute_process(COMMAND ${CLANG} -std=c++17 -fsyntax-only -march=native -Wall -Wextra -Werror -I${GENERATED_DIR}
                          -I${RUNTIME_INCLUDE} -isystem ${EIGEN_INCLUDE} ${GENERATED_DIR}/${c}/${c}.cpp
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${c}: clang++ -Wall -Wextra -Werror -march=native fails:\n${err}")
  endif()
  message(STATUS "${c}: no warning with ${CLANG}")
endforeach()
