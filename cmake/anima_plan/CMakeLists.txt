# anima-plan: the manifest expansion of anima-bake (bake/pipeline/src/manifest.cpp and
# step_format.cpp, compiled from the same files) as a small host tool that CMake builds and runs
# at configure time, when anima-bake itself does not exist yet. cmake/AnimaBake.cmake drives it.
cmake_minimum_required(VERSION 3.22)
project(AnimaPlan LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT ANIMA_SOURCE_DIR)
  message(FATAL_ERROR "anima-plan: set ANIMA_SOURCE_DIR to the Anima source folder")
endif()
add_executable(anima-plan
  ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  ${ANIMA_SOURCE_DIR}/bake/pipeline/src/manifest.cpp
  ${ANIMA_SOURCE_DIR}/bake/pipeline/src/step_format.cpp)
target_include_directories(anima-plan PRIVATE
  ${ANIMA_SOURCE_DIR}/bake/pipeline/include ${ANIMA_SOURCE_DIR}/runtime/core/include)
find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND)
  target_link_libraries(anima-plan PRIVATE nlohmann_json::nlohmann_json)
endif()
# One fixed location whatever the generator or configuration.
set_target_properties(anima-plan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
foreach(config Debug Release RelWithDebInfo MinSizeRel)
  string(TOUPPER ${config} upper)
  set_target_properties(anima-plan PROPERTIES RUNTIME_OUTPUT_DIRECTORY_${upper} ${CMAKE_BINARY_DIR})
endforeach()
