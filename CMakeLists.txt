cmake_minimum_required(VERSION 3.22)
project(Anima VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANIMA_BUILD_TESTS "Build the test suites" ON)
option(ANIMA_BUILD_SAMPLES "Build the samples (the game needs Vulkan and GLFW)" ON)
option(ANIMA_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(ANIMA_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANIMA_BUILD_BENCHMARKS "Build the benchmark executables (tests/bench, docs/benchmarks.md)" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

if(ANIMA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ANIMA_BUILD_FUZZERS)
  # Instrument every library for coverage; fuzz targets add the libFuzzer main (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(glm REQUIRED)

include(cmake/AnimaWarnings.cmake)
include(cmake/AnimaModule.cmake)

add_subdirectory(runtime)
add_subdirectory(bake)

# Where the shared motion data lives (tests with the `realdata` label skip when it is absent).
set(ANIMA_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Folder holding motiondata/")

include(cmake/AnimaBake.cmake)
add_subdirectory(content)

if(ANIMA_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(ANIMA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ANIMA_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(ANIMA_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()

# CMake package for host engines and pipelines: find_package(anima) gives anima::runtime (and
# each runtime module, anima::core, ...), anima::bake, the anima-bake command and the
# anima_add_bake_step / anima_add_content functions (docs/embedding.md).
include(CMakePackageConfigHelpers)
install(EXPORT animaTargets NAMESPACE anima:: DESTINATION lib/cmake/anima)
configure_package_config_file(cmake/animaConfig.cmake.in ${CMAKE_BINARY_DIR}/animaConfig.cmake
  INSTALL_DESTINATION lib/cmake/anima)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/animaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/animaConfig.cmake ${CMAKE_BINARY_DIR}/animaConfigVersion.cmake
  cmake/AnimaBake.cmake DESTINATION lib/cmake/anima)
