# Koch (2017) Appendix A.2 behaviour analysis on the koch2017 model.
# The experiments live in a library so that tests/models checks exactly the code the program runs.
add_library(holdfast_appendix_a2 STATIC appendix_a2.cpp)
add_library(holdfast::appendix_a2 ALIAS holdfast_appendix_a2)
target_include_directories(holdfast_appendix_a2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(holdfast_appendix_a2 PUBLIC holdfast::models PRIVATE holdfast::warnings fmt::fmt)
target_compile_features(holdfast_appendix_a2 PUBLIC cxx_std_17)

add_executable(holdfast-appendix-a2 main.cpp)
target_link_libraries(holdfast-appendix-a2 PRIVATE holdfast_appendix_a2 holdfast::models holdfast::warnings fmt::fmt)
target_compile_definitions(holdfast-appendix-a2 PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
