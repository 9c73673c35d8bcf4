holdfast_add_test(holdfast_generated_tests
  SOURCES koch2017_test.cpp offset_free_test.cpp
  LIBS holdfast::koch2017 holdfast::koch2017_offset_free holdfast::koch2017_lagged holdfast::generator)

# Stale generated code fails CI: regenerate every spec into the build tree and compare bytes.
add_test(NAME generated_up_to_date
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:holdfast-generate> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/regenerated -P ${CMAKE_CURRENT_SOURCE_DIR}/check_up_to_date.cmake)
