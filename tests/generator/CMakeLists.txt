holdfast_add_test(holdfast_generator_tests
  SOURCES condense_test.cpp
  LIBS holdfast::generator)
