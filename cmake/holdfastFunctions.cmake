# CMake functions for users' controllers (docs/your-vehicle.md), in this project and from the
# installed package (find_package(holdfast) loads this file):
#
#   holdfast_add_controller(<name> SPEC <spec.toml> [OUTPUT_DIR <dir>])
#     Runs holdfast-generate at build time (again whenever the spec, its vehicle file or the
#     generator change) into <dir> (default: <build>/holdfast_generated/<name>) and defines the
#     static library holdfast::<name> (target holdfast_generated_<name>). <name> must be the
#     spec's [controller].name.
#
#   holdfast_add_validation_tool(<executable> CONTROLLERS <name>... [SCENARIOS_DIR <dir>])
#     Builds holdfast-validate for these controllers (closed loop on scenario files, --bench,
#     campaigns): one registration source per controller is written from its generated
#     Descriptor, so no per-controller code is written by hand.
#
# Each controller target carries HOLDFAST_SPEC (the spec's absolute path) and HOLDFAST_NAMESPACE.
include_guard(GLOBAL)

set(_holdfast_functions_dir ${CMAKE_CURRENT_LIST_DIR})

# The value of `key = "…"` in a spec file (first match), or "" (the generator validates the file).
function(_holdfast_spec_string spec key out)
  file(STRINGS ${spec} lines REGEX "^[ \t]*${key}[ \t]*=[ \t]*\"[^\"]*\"")
  set(value "")
  if(lines)
    list(GET lines 0 line)
    string(REGEX REPLACE "^[ \t]*${key}[ \t]*=[ \t]*\"([^\"]*)\".*$" "\\1" value "${line}")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# The generator executable target: the project's own, or the installed package's.
function(_holdfast_generator out)
  if(TARGET holdfast-generate)
    set(${out} holdfast-generate PARENT_SCOPE)
  elseif(TARGET holdfast::generate)
    set(${out} holdfast::generate PARENT_SCOPE)
  else()
    message(FATAL_ERROR "holdfast_add_controller: no holdfast-generate. Fix: configure holdfast with "
                        "HOLDFAST_BUILD_GENERATOR=ON (the default) and install it, then find_package(holdfast)")
  endif()
endfunction()

function(holdfast_add_controller name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "SPEC;OUTPUT_DIR" "")
  if(NOT arg_SPEC)
    message(FATAL_ERROR "holdfast_add_controller(${name}): no SPEC. Fix: holdfast_add_controller(${name} SPEC <file.toml>)")
  endif()
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "holdfast_add_controller(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}. Fix: give SPEC and OUTPUT_DIR only")
  endif()
  if(NOT name MATCHES "^[a-z][a-z0-9_]*$")
    message(FATAL_ERROR "holdfast_add_controller(${name}): not a controller name. Fix: lower-case letters, digits and _ (the spec's [controller].name)")
  endif()
  get_filename_component(spec ${arg_SPEC} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT EXISTS ${spec})
    message(FATAL_ERROR "holdfast_add_controller(${name}): spec ${spec} does not exist. Fix: check SPEC")
  endif()
  _holdfast_spec_string(${spec} name spec_name)
  if(NOT spec_name STREQUAL name)
    message(FATAL_ERROR "holdfast_add_controller(${name}): ${spec} names the controller \"${spec_name}\". "
                        "Fix: call holdfast_add_controller(${spec_name} ...) or set [controller].name = \"${name}\"")
  endif()
  _holdfast_spec_string(${spec} namespace cpp_namespace)
  if(cpp_namespace STREQUAL "")
    set(cpp_namespace holdfast::generated::${name})
  endif()
  get_filename_component(spec_dir ${spec} DIRECTORY)
  set(depends ${spec})
  _holdfast_spec_string(${spec} vehicle vehicle)
  if(NOT vehicle STREQUAL "")
    get_filename_component(vehicle ${vehicle} ABSOLUTE BASE_DIR ${spec_dir})
    list(APPEND depends ${vehicle})
  endif()
  set(root ${arg_OUTPUT_DIR})
  if(NOT root)
    set(root ${CMAKE_CURRENT_BINARY_DIR}/holdfast_generated)
  endif()
  set(out ${root}/${name})
  _holdfast_generator(generator)
  add_custom_command(
    OUTPUT ${out}/${name}.hpp ${out}/${name}.cpp
    COMMAND ${generator} --spec ${spec} --out ${out}
    DEPENDS ${depends} ${generator}
    COMMENT "holdfast-generate: ${spec} -> ${out}"
    VERBATIM)
  add_library(holdfast_generated_${name} STATIC ${out}/${name}.cpp ${out}/${name}.hpp)
  add_library(holdfast::${name} ALIAS holdfast_generated_${name})
  target_include_directories(holdfast_generated_${name} PUBLIC $<BUILD_INTERFACE:${root}>)
  if(TARGET holdfast::runtime)
    target_link_libraries(holdfast_generated_${name} PUBLIC holdfast::runtime)
  endif()
  target_compile_features(holdfast_generated_${name} PUBLIC cxx_std_17)
  target_compile_options(holdfast_generated_${name} PRIVATE
    "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-exceptions;-fno-rtti;-Wall;-Wextra;-Wpedantic;-Wshadow>")
  set_target_properties(holdfast_generated_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        HOLDFAST_SPEC ${spec} HOLDFAST_NAMESPACE ${cpp_namespace})
endfunction()

function(holdfast_add_validation_tool executable)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "SCENARIOS_DIR" "CONTROLLERS")
  if(NOT arg_CONTROLLERS)
    message(FATAL_ERROR "holdfast_add_validation_tool(${executable}): no CONTROLLERS. Fix: list the controllers, e.g. CONTROLLERS my_rov")
  endif()
  if(NOT TARGET holdfast::validation)
    message(FATAL_ERROR "holdfast_add_validation_tool(${executable}): no holdfast::validation library. Fix: build holdfast with "
                        "HOLDFAST_BUILD_EXAMPLES=ON (the default) and install it")
  endif()
  set(scenarios ${arg_SCENARIOS_DIR})
  if(NOT scenarios)
    set(scenarios ${HOLDFAST_SCENARIOS_DIR})
  endif()
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${executable}_registry)
  set(sources "")
  set(declarations "")
  set(entries "")
  foreach(c ${arg_CONTROLLERS})
    if(NOT TARGET holdfast_generated_${c})
      message(FATAL_ERROR "holdfast_add_validation_tool(${executable}): no controller ${c}. Fix: holdfast_add_controller(${c} SPEC ...) first")
    endif()
    get_target_property(spec holdfast_generated_${c} HOLDFAST_SPEC)
    get_target_property(cpp_namespace holdfast_generated_${c} HOLDFAST_NAMESPACE)
    if(NOT spec OR NOT cpp_namespace)
      message(FATAL_ERROR "holdfast_add_validation_tool(${executable}): ${c} has no spec. Fix: define it with holdfast_add_controller")
    endif()
    file(CONFIGURE OUTPUT ${dir}/register_${c}.cpp CONTENT
"// Generated by holdfast_add_validation_tool(${executable}). DO NOT EDIT.
#include \"closed_loop_impl.hpp\"
#include \"${c}/${c}.hpp\"

namespace holdfast::validation {
RegisteredController Register_${c}() {
  return MakeRegisteredController<${cpp_namespace}::Descriptor>(\"${spec}\");
}
}  // namespace holdfast::validation
" @ONLY)
    list(APPEND sources ${dir}/register_${c}.cpp)
    string(APPEND declarations "RegisteredController Register_${c}();\n")
    string(APPEND entries "      Register_${c}(),\n")
  endforeach()
  file(CONFIGURE OUTPUT ${dir}/registered_controllers.cpp CONTENT
"// Generated by holdfast_add_validation_tool(${executable}). DO NOT EDIT.
#include \"registry.hpp\"

namespace holdfast::validation {
${declarations}
const std::vector<RegisteredController>& RegisteredControllers() {
  static const std::vector<RegisteredController> all{
${entries}  };
  return all;
}
}  // namespace holdfast::validation
" @ONLY)
  list(APPEND sources ${dir}/registered_controllers.cpp)
  # The registrations as a library of their own (<executable>_controllers), so tests can link them too.
  add_library(${executable}_controllers OBJECT ${sources})  # objects: no static-library order with holdfast::validation
  list(TRANSFORM arg_CONTROLLERS PREPEND holdfast:: OUTPUT_VARIABLE controller_targets)
  target_link_libraries(${executable}_controllers PUBLIC holdfast::validation ${controller_targets})
  add_executable(${executable} ${HOLDFAST_VALIDATION_MAIN})
  target_link_libraries(${executable} PRIVATE ${executable}_controllers)
  target_compile_definitions(${executable} PRIVATE HOLDFAST_SCENARIOS_DIR="${scenarios}"
                             HOLDFAST_PLOT_SCRIPT="${HOLDFAST_PLOT_SCRIPT}")
  if(TARGET holdfast::warnings)
    target_link_libraries(${executable}_controllers PRIVATE holdfast::warnings)
    target_link_libraries(${executable} PRIVATE holdfast::warnings)
  endif()
endfunction()
