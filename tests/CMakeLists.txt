# Test suites. Folders mirror runtime/ and bake/. One executable per area keeps links few on 2 cores.
find_package(doctest REQUIRED)
include(doctest)

add_library(anima_test_main OBJECT test_main.cpp)
target_link_libraries(anima_test_main PUBLIC doctest::doctest)

# anima_add_test_suite(name LABELS a;b SOURCES ... LIBS ...)
function(anima_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:anima_test_main>)
  target_link_libraries(${name} PRIVATE doctest::doctest ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    ANIMA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ANIMA_SHARED_DIR="${ANIMA_SHARED_DIR}"
    ANIMA_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    ANIMA_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
  anima_warnings(${name})
  doctest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}"
    SKIP_REGULAR_EXPRESSION "ANIMA-SKIP")
endfunction()

file(GLOB_RECURSE RUNTIME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cpp)
anima_add_test_suite(anima_runtime_tests LABELS runtime SOURCES ${RUNTIME_TESTS} LIBS anima_runtime)

file(GLOB_RECURSE BAKE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bake/*.cpp)
anima_add_test_suite(anima_bake_tests LABELS bake SOURCES ${BAKE_TESTS} LIBS anima_bake)
add_dependencies(anima_bake_tests anima-bake)

file(GLOB_RECURSE REALDATA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/realdata/*.cpp)
if(REALDATA_TESTS)
  anima_add_test_suite(anima_realdata_tests LABELS realdata SOURCES ${REALDATA_TESTS} LIBS anima_bake)
endif()

file(GLOB INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cpp)
if(INTEGRATION_TESTS)
  anima_add_test_suite(anima_integration_tests LABELS integration SOURCES ${INTEGRATION_TESTS} LIBS anima_bake)
  add_dependencies(anima_integration_tests anima-bake anima_content)
endif()

file(GLOB TEST_CMAKE_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${TEST_CMAKE_PARTS})
  include(${part})
endforeach()
