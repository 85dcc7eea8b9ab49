# Bake steps as build-system commands (docs/content-pipeline.md).
#
# anima_add_bake_step(OUTPUT out [INPUTS in...] COMMAND subcommand args... [NAME text] [DEPENDS ...])
#   One hermetic bake step: an add_custom_command that runs $<TARGET_FILE:anima-bake> with
#   `subcommand args...`, rebuilt when an input or the anima-bake binary changes. Use absolute
#   paths (the command runs in CMAKE_CURRENT_BINARY_DIR). Add the OUTPUT to a target's DEPENDS.
#
# anima_add_content(MANIFEST path OUTPUT_DIR dir TARGET name [MOTIONDATA dir] [EXCLUDE_FROM_ALL])
#   Every step of a content manifest as its own anima_add_bake_step, so Ninja runs independent
#   steps in parallel and reruns exactly the ones whose inputs changed, plus a custom target
#   `name` (in ALL unless EXCLUDE_FROM_ALL) that depends on every output. The steps come from the
#   expansion code of `anima-bake build` itself: at configure time a small host tool compiled from
#   the same sources (cmake/anima_plan) prints them in the form of
#   `anima-bake build MANIFEST -o DIR --list --format cmake`; editing the manifest re-runs CMake.
#   Set ANIMA_BAKE_PLANNER to an existing anima-bake (or anima-plan) to skip that bootstrap.
#
# ANIMA_BAKE_TOOL names the target that runs the steps (default: anima-bake).
include_guard(GLOBAL)

set(_ANIMA_BAKE_CMAKE_DIR "${CMAKE_CURRENT_LIST_DIR}")
get_filename_component(_ANIMA_BAKE_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(ANIMA_BAKE_PLANNER "" CACHE FILEPATH
  "Program printing manifest steps (anima-bake or anima-plan); empty builds anima-plan at configure time")

function(anima_add_bake_step)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "" "OUTPUT;NAME" "INPUTS;COMMAND;DEPENDS")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "anima_add_bake_step: unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_OUTPUT OR NOT ARG_COMMAND)
    message(FATAL_ERROR "anima_add_bake_step: OUTPUT and COMMAND are required")
  endif()
  set(tool anima-bake)
  if(ANIMA_BAKE_TOOL)
    set(tool ${ANIMA_BAKE_TOOL})
  endif()
  if(NOT ARG_NAME)
    get_filename_component(out_name "${ARG_OUTPUT}" NAME)
    list(GET ARG_COMMAND 0 sub)
    set(ARG_NAME "${sub} ${out_name}")
  endif()
  get_filename_component(output "${ARG_OUTPUT}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  set(inputs "")
  foreach(in IN LISTS ARG_INPUTS)
    get_filename_component(in "${in}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND inputs "${in}")
  endforeach()
  # ANIMA_BAKE_STEP_EXTRA_DEPENDS: set by anima_add_content for generators that do not rerun a
  # command whose command line changed (Ninja does, so it gets none).
  add_custom_command(OUTPUT "${output}"
    COMMAND "$<TARGET_FILE:${tool}>" ${ARG_COMMAND}
    DEPENDS ${inputs} ${tool} ${ARG_DEPENDS} ${ANIMA_BAKE_STEP_EXTRA_DEPENDS}
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    COMMENT "anima-bake ${ARG_NAME}"
    VERBATIM)
endfunction()

# Builds cmake/anima_plan once per build tree (incrementally on later configures) and returns it.
function(_anima_bake_planner out_var)
  if(ANIMA_BAKE_PLANNER)
    set(${out_var} "${ANIMA_BAKE_PLANNER}" PARENT_SCOPE)
    return()
  endif()
  get_property(planner GLOBAL PROPERTY _ANIMA_BAKE_PLANNER)
  if(planner)
    set(${out_var} "${planner}" PARENT_SCOPE)
    return()
  endif()
  set(dir "${CMAKE_BINARY_DIR}/_anima_plan")
  if(NOT EXISTS "${dir}/CMakeCache.txt")
    set(args -S "${_ANIMA_BAKE_CMAKE_DIR}/anima_plan" -B "${dir}" -G "${CMAKE_GENERATOR}"
      "-DANIMA_SOURCE_DIR=${_ANIMA_BAKE_SOURCE_DIR}" "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DCMAKE_BUILD_TYPE=")
    if(CMAKE_MAKE_PROGRAM)
      list(APPEND args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
    endif()
    execute_process(COMMAND "${CMAKE_COMMAND}" ${args}
      RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
    if(rc)
      message(FATAL_ERROR "anima_add_content: configuring anima-plan failed:\n${log}")
    endif()
  endif()
  message(STATUS "Building anima-plan (manifest expansion for anima_add_content)")
  execute_process(COMMAND "${CMAKE_COMMAND}" --build "${dir}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(rc)
    message(FATAL_ERROR "anima_add_content: building anima-plan failed:\n${log}")
  endif()
  # A changed expansion rule must regenerate every steps file.
  file(GLOB plan_sources "${_ANIMA_BAKE_SOURCE_DIR}/bake/pipeline/src/manifest.cpp"
    "${_ANIMA_BAKE_SOURCE_DIR}/bake/pipeline/src/step_format.cpp"
    "${_ANIMA_BAKE_SOURCE_DIR}/bake/pipeline/include/anima/bake/manifest.h"
    "${_ANIMA_BAKE_CMAKE_DIR}/anima_plan/*")
  set_property(DIRECTORY "${CMAKE_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${plan_sources})
  set_property(GLOBAL PROPERTY _ANIMA_BAKE_PLANNER "${dir}/anima-plan")
  set(${out_var} "${dir}/anima-plan" PARENT_SCOPE)
endfunction()

function(anima_add_content)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "EXCLUDE_FROM_ALL" "MANIFEST;OUTPUT_DIR;TARGET;MOTIONDATA" "")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "anima_add_content: unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_MANIFEST OR NOT ARG_OUTPUT_DIR OR NOT ARG_TARGET)
    message(FATAL_ERROR "anima_add_content: MANIFEST, OUTPUT_DIR and TARGET are required")
  endif()
  get_filename_component(manifest "${ARG_MANIFEST}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  get_filename_component(out_dir "${ARG_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  _anima_bake_planner(planner)
  set(command "${planner}" build "${manifest}" -o "${out_dir}" --list --format cmake)
  if(ARG_MOTIONDATA)
    list(APPEND command --motiondata "${ARG_MOTIONDATA}")
  endif()
  execute_process(COMMAND ${command}
    RESULT_VARIABLE rc OUTPUT_VARIABLE steps ERROR_VARIABLE err)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${manifest}")
  if(rc)
    # One line, unwrapped (a leading space keeps CMake from reflowing it), without the planner's
    # own prefix: "anima_add_content: content/anima.json: characters[0].source: ...".
    string(STRIP "${err}" err)
    string(REGEX REPLACE "^(anima-bake build|anima-plan): " "" err "${err}")
    message(FATAL_ERROR " anima_add_content: ${err}")
  endif()
  set(steps_file "${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET}.steps.cmake")
  set(old "")
  if(EXISTS "${steps_file}")
    file(READ "${steps_file}" old)
  endif()
  if(NOT old STREQUAL steps)
    file(WRITE "${steps_file}" "${steps}")
  endif()
  if(NOT CMAKE_GENERATOR MATCHES "Ninja")
    set(ANIMA_BAKE_STEP_EXTRA_DEPENDS "${manifest}")
  endif()
  set(ANIMA_CONTENT_OUTPUTS "")
  include("${steps_file}")
  set(all ALL)
  if(ARG_EXCLUDE_FROM_ALL)
    set(all "")
  endif()
  add_custom_target(${ARG_TARGET} ${all} DEPENDS ${ANIMA_CONTENT_OUTPUTS})
  set_property(TARGET ${ARG_TARGET} PROPERTY ANIMA_CONTENT_OUTPUTS "${ANIMA_CONTENT_OUTPUTS}")
endfunction()
