# Google Benchmark programs. They read the real problem files from ../shared/data (skipped when absent)
# and print ratios against baselines measured in the same run.
add_executable(belief_bench belief_bench.cpp)
target_link_libraries(belief_bench PRIVATE beliefguard_io benchmark::benchmark beliefguard_flags)
target_compile_definitions(belief_bench PRIVATE
  BELIEFGUARD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(grid_bench grid_bench.cpp)
target_link_libraries(grid_bench PRIVATE beliefguard_math benchmark::benchmark beliefguard_flags)
