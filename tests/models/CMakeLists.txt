# koch2017 model, RK4 simulator, and (when the examples are built) the Appendix A.2 reproduction.
set(holdfast_models_test_sources koch2017_test.cpp koch2017_perturbation_test.cpp simulator_test.cpp fossen_test.cpp reach_alpha5_test.cpp)
set(holdfast_models_test_libs holdfast::models)
if(TARGET holdfast_appendix_a2)
  list(APPEND holdfast_models_test_sources appendix_a2_test.cpp)
  list(APPEND holdfast_models_test_libs holdfast::appendix_a2)
endif()
holdfast_add_test(holdfast_models_tests SOURCES ${holdfast_models_test_sources} LIBS ${holdfast_models_test_libs})
