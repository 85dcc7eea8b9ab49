# anima-latent-bench: training time, per-call cost and sparse-predictor measurements of the latent
# model (docs/benchmarks.md, section "Latent model"). Not a test: it prints numbers.
add_executable(anima-latent-bench latent_bench.cpp)
target_link_libraries(anima-latent-bench PRIVATE anima_bake)
anima_warnings(anima-latent-bench)
