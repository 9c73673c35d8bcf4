# Desktop examples and validation: they simulate the plant with holdfast::models (double).
if(NOT TARGET fmt::fmt)
  find_package(fmt REQUIRED)  # found at the top level only when HOLDFAST_BUILD_GENERATOR is ON
endif()

add_subdirectory(appendix_a2)

# Other examples join when their folder has a CMakeLists.txt.
foreach(example validation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${example}/CMakeLists.txt)
    add_subdirectory(${example})
  endif()
endforeach()
