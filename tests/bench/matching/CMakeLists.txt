# anima-match-bench: motion matching's search and per-frame costs and memory against dataset size
# (docs/matching.md). Not a test: it prints a table.
add_executable(anima-match-bench match_bench.cpp)
target_link_libraries(anima-match-bench PRIVATE anima_runtime anima_bake)
target_compile_definitions(anima-match-bench PRIVATE ANIMA_BENCH_SHARED_DIR="${ANIMA_SHARED_DIR}")
anima_warnings(anima-match-bench)
