# Test suites: one executable per module, in folders mirroring the sources (tests/runtime/<module>/
# tests runtime/<module>/, tests/bake/<module>/ tests bake/<module>/, tests/content/humanoid/
# tests content/humanoid/), each linking only its module, plus the cross-module suites realdata,
# integration and render. Labels: the side (runtime, bake, content), the module, and the suite.
find_package(doctest REQUIRED)
include(doctest)

add_library(anima_test_main OBJECT test_main.cpp)
target_link_libraries(anima_test_main PUBLIC doctest::doctest)

# anima_add_test_suite(name LABELS a;b SOURCES ... LIBS ... [TOOLS target...])
# TOOLS: executables the tests run (built first, not linked).
function(anima_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES;LIBS;TOOLS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:anima_test_main>)
  target_link_libraries(${name} PRIVATE doctest::doctest ${ARG_LIBS})
  # stb_image (tests/png_test_util.h) decodes the PNGs the image-content tests check; required,
  # so those checks cannot drop out of a build.
  if(NOT TARGET PkgConfig::ANIMA_TEST_STB)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(ANIMA_TEST_STB REQUIRED IMPORTED_TARGET GLOBAL stb)
  endif()
  target_link_libraries(${name} PRIVATE PkgConfig::ANIMA_TEST_STB)
  target_compile_definitions(${name} PRIVATE
    ANIMA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ANIMA_SHARED_DIR="${ANIMA_SHARED_DIR}"
    ANIMA_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    ANIMA_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
  if(ARG_TOOLS)
    add_dependencies(${name} ${ARG_TOOLS})
  endif()
  anima_warnings(${name})
  # Skips: a test case that cannot run calls ANIMA_SKIP (test_util.h). Outside CI it prints
  # "ANIMA-SKIP: <reason>" and exits 0, which this regular expression makes a visible ctest skip;
  # with CI=true it fails instead and prints no "ANIMA-SKIP", so ctest counts a failure.
  doctest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}"
    SKIP_REGULAR_EXPRESSION "ANIMA-SKIP")
endfunction()

# anima_add_module_tests(side module LIBS ... [TOOLS ...]): every .cpp in tests/<side>/<module>/.
function(anima_add_module_tests side module)
  cmake_parse_arguments(ARG "" "" "LIBS;TOOLS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${side}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  # One label "<side>-<module>": doctest_discover_tests passes only the first of several labels
  # on, and ctest -L is a regular expression, so `-L runtime`, `-L constraints` and
  # `-L runtime-core` all select by it.
  anima_add_test_suite(anima_${side}_${module}_tests LABELS "${side}-${module}"
    SOURCES ${sources} LIBS ${ARG_LIBS} TOOLS ${ARG_TOOLS})
endfunction()

anima_add_module_tests(runtime core LIBS anima_core)
anima_add_module_tests(runtime latent LIBS anima_latent)
anima_add_module_tests(runtime character LIBS anima_character TOOLS anima-bake)
anima_add_module_tests(runtime registry LIBS anima_registry)
anima_add_module_tests(runtime constraints LIBS anima_constraints anima_bake_import TOOLS anima-bake)
anima_add_module_tests(runtime segments LIBS anima_segments)
anima_add_module_tests(runtime planner LIBS anima_planner)
anima_add_module_tests(runtime doodle LIBS anima_doodle anima_authoring anima_bake_import TOOLS anima-bake)
anima_add_module_tests(runtime matching LIBS anima_matching anima_registry TOOLS anima-bake)
anima_add_module_tests(runtime control LIBS anima_control TOOLS anima-bake)
anima_add_module_tests(runtime baselines LIBS anima_baselines TOOLS anima-bake)

anima_add_module_tests(bake pack LIBS anima_bake_pack TOOLS anima-bake)
anima_add_module_tests(bake import LIBS anima_bake_import TOOLS anima-bake)
anima_add_module_tests(bake preview LIBS anima_bake_preview)
anima_add_module_tests(bake latent LIBS anima_bake_latent anima_bake_pipeline TOOLS anima-bake)
anima_add_module_tests(bake pipeline LIBS anima_bake_pipeline TOOLS anima-bake)
anima_add_module_tests(bake cleanup LIBS anima_bake_cleanup TOOLS anima-bake)
anima_add_module_tests(bake segments LIBS anima_bake_segments anima_bake_import anima_registry TOOLS anima-bake)
anima_add_module_tests(bake planner LIBS anima_bake_planner anima_bake_import TOOLS anima-bake)
anima_add_module_tests(bake matching LIBS anima_bake_matching TOOLS anima-bake)
anima_add_module_tests(bake policy LIBS anima_bake_policy anima_bake_pipeline TOOLS anima-bake)
anima_add_module_tests(bake baselines LIBS anima_bake_baselines TOOLS anima-bake)
anima_add_module_tests(content humanoid LIBS anima_authoring anima_bake_preview TOOLS anima-bake)

# The realdata suite is always registered, whether or not ../shared/motiondata exists: without
# it every case skips (a failure with CI=true, ANIMA_SKIP in test_util.h), never vanishes.
file(GLOB_RECURSE REALDATA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/realdata/*.cpp)
if(NOT REALDATA_TESTS)
  message(FATAL_ERROR "tests/realdata/ holds no test sources")
endif()
anima_add_test_suite(anima_realdata_tests LABELS realdata SOURCES ${REALDATA_TESTS}
  LIBS anima_bake_import anima_bake_latent anima_bake_segments)
# The skip rule itself, on the realdata suite with a motion data folder that does not exist:
# with CI=true the case fails, without CI it exits 0 printing ANIMA-SKIP (ctest's skip).
add_test(NAME "harness: a missing motiondata folder skips locally and fails with CI=true"
  COMMAND ${CMAKE_COMMAND} -DSUITE=$<TARGET_FILE:anima_realdata_tests>
          "-DCASE=realdata: anima-bake import and export on a CMU capture"
          -DNOWHERE=${CMAKE_BINARY_DIR}/test-tmp/anima-no-such-motiondata-folder
          -P ${CMAKE_CURRENT_SOURCE_DIR}/harness/check_skip_rule.cmake)
set_tests_properties("harness: a missing motiondata folder skips locally and fails with CI=true"
  PROPERTIES LABELS "harness;realdata")

file(GLOB INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cpp)
anima_add_test_suite(anima_integration_tests LABELS integration SOURCES ${INTEGRATION_TESTS}
  LIBS anima_bake_pack TOOLS anima-bake anima_content)

file(GLOB TEST_CMAKE_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${TEST_CMAKE_PARTS})
  include(${part})
endforeach()
