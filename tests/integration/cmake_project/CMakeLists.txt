# A stand-alone project that uses cmake/AnimaBake.cmake the way a studio would, driven by
# tests/integration/cmake_content_test.cpp. fake-bake stands in for anima-bake so the test sees
# which steps Ninja runs; ANIMA_BAKE_PLANNER points at the real anima-bake.
cmake_minimum_required(VERSION 3.22)
project(AnimaContentCheck LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
include(${ANIMA_SOURCE}/cmake/AnimaBake.cmake)

add_executable(fake-bake fake_bake.cpp)
set(ANIMA_BAKE_TOOL fake-bake)

anima_add_content(MANIFEST ${MANIFEST} OUTPUT_DIR ${CMAKE_BINARY_DIR}/packs TARGET content)

set(extra ${CMAKE_BINARY_DIR}/packs/extra.anpk)
anima_add_bake_step(OUTPUT ${extra} INPUTS ${EXTRA_INPUT} COMMAND author extra -o ${extra})
add_custom_target(extra_content ALL DEPENDS ${extra})
