# anima-segments-bench: throughput, linearity, beam, streaming and held-out reconstruction of
# example-based control on the CMU walks and salsa pairs (docs/segments.md, "Measured"). Not a
# test: it prints tables.
add_executable(anima-segments-bench segments_bench.cpp)
target_link_libraries(anima-segments-bench PRIVATE anima_bake_segments anima_bake_import anima_constraints)
target_compile_definitions(anima-segments-bench PRIVATE ANIMA_BENCH_SHARED_DIR="${ANIMA_SHARED_DIR}")
anima_warnings(anima-segments-bench)
