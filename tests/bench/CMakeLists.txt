# Benchmark executables (ANIMA_BUILD_BENCHMARKS). They print tables for docs/benchmarks.md and
# are not tests: nothing here is registered with CTest.
add_subdirectory(latent)
add_subdirectory(segments)
add_subdirectory(planner)
add_subdirectory(matching)

# anima-bench: runtime per-frame costs, clip sampling + FK per character and per joint on the
# default packs (docs/benchmarks.md, section "Runtime: clip sampling and FK"). Not a test. It links
# the bake library only to import a glTF/BVH source in memory when its pack is not there.
add_executable(anima-bench anima_bench.cpp)
target_link_libraries(anima-bench PRIVATE anima_runtime anima_bake)
target_compile_definitions(anima-bench PRIVATE ANIMA_BENCH_SHARED_DIR="${ANIMA_SHARED_DIR}")
anima_warnings(anima-bench)
target_include_directories(anima-bench PRIVATE ${CMAKE_SOURCE_DIR}/samples/embed)  # worker_pool.h
