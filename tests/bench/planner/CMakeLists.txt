# anima-planner-bench: the grasp-based planner over many seeds per scenario, one table row per
# scenario (docs/planner.md, "Measured"). Not a test.
add_executable(anima-planner-bench planner_bench.cpp)
target_link_libraries(anima-planner-bench PRIVATE anima_bake_planner)
anima_warnings(anima-planner-bench)
