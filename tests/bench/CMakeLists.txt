# Benchmark executables (ANIMA_BUILD_BENCHMARKS). They print tables for docs/benchmarks.md and
# are not tests: nothing here is registered with CTest.
add_subdirectory(latent)
