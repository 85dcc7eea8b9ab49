# libFuzzer targets: configure with CC=clang CXX=clang++ -DANIMA_BUILD_FUZZERS=ON (see docs/testing.md).
# Every fuzz_<name>.cpp becomes build/bin/fuzz-<name>; crashers found are kept in
# tests/fuzz/regressions/<name>/ and replayed by the regular test suites.
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  string(REPLACE "fuzz_" "fuzz-" target ${stem})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE anima_bake)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
