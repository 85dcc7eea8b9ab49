# anima_add_module(<target> EXPORT_NAME <name> [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#
# One library per module folder (runtime/<module>/, bake/<module>/): sources in src/, public
# headers in include/. A module sees only its own include/ folder and those of the modules it
# links, so an include across a boundary that is not declared here fails the build. The target is
# exported as anima::<name> (docs/architecture.md lists every module and its dependencies).
include_guard(GLOBAL)

function(anima_add_module target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "EXPORT_NAME" "PUBLIC_DEPS;PRIVATE_DEPS")
  if(ARG_UNPARSED_ARGUMENTS OR NOT ARG_EXPORT_NAME)
    message(FATAL_ERROR "anima_add_module(${target}): EXPORT_NAME is required; unexpected: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(${target} STATIC ${sources})
  add_library(anima::${ARG_EXPORT_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_EXPORT_NAME} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  anima_warnings(${target})
  install(TARGETS ${target} EXPORT animaTargets ARCHIVE DESTINATION lib)
  install(DIRECTORY include/ DESTINATION include)
endfunction()

# anima_add_umbrella(<target> EXPORT_NAME <name> MODULES ...): an interface library linking
# every module of one side (anima::runtime, anima::bake).
function(anima_add_umbrella target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "EXPORT_NAME" "MODULES")
  add_library(${target} INTERFACE)
  add_library(anima::${ARG_EXPORT_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_EXPORT_NAME})
  target_link_libraries(${target} INTERFACE ${ARG_MODULES})
  install(TARGETS ${target} EXPORT animaTargets)
endfunction()
