# Checked-in generated controllers, one folder each (emitted by holdfast-generate; do not edit).
file(GLOB holdfast_controller_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${holdfast_controller_dirs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
    # What holdfast_add_validation_tool needs: the spec it came from and its namespace.
    set(spec ${PROJECT_SOURCE_DIR}/specs/${dir}.toml)
    _holdfast_spec_string(${spec} namespace cpp_namespace)
    if(cpp_namespace STREQUAL "")
      set(cpp_namespace holdfast::generated::${dir})
    endif()
    set_target_properties(holdfast_generated_${dir} PROPERTIES HOLDFAST_SPEC ${spec} HOLDFAST_NAMESPACE ${cpp_namespace})
  endif()
endforeach()
