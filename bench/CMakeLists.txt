# Google Benchmark programs. They read the real problem files from ../shared/data (skipped when absent)
# and print ratios against baselines measured in the same run.
add_executable(belief_bench belief_bench.cpp)
target_link_libraries(belief_bench PRIVATE beliefguard_io benchmark::benchmark beliefguard_flags)
target_compile_definitions(belief_bench PRIVATE
  BELIEFGUARD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

# A flat model's replica step and arbiter decision against filter's update and shield's decision.
add_executable(mission_step_bench mission_step_bench.cpp)
target_link_libraries(mission_step_bench PRIVATE beliefguard_belief_service beliefguard_config benchmark::benchmark
  beliefguard_flags)
target_compile_definitions(mission_step_bench PRIVATE
  BELIEFGUARD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(grid_bench grid_bench.cpp)
target_link_libraries(grid_bench PRIVATE beliefguard_mission benchmark::benchmark beliefguard_flags)

# Per-step latency of the distributed mission over DDS (issue 4): spawns the real service processes,
# plays the world and the agents, and measures ddsperf ping/pong in the same run (bench/step_latency.sh).
if(TARGET beliefguard_dds AND BELIEFGUARD_SERVICES_DDS)
  add_executable(step_latency_bench step_latency_bench.cpp)
  target_link_libraries(step_latency_bench PRIVATE beliefguard_belief_service beliefguard_planner_service
    beliefguard_arbiter_service beliefguard_config beliefguard_process_group benchmark::benchmark beliefguard_flags)
  target_compile_definitions(step_latency_bench PRIVATE
    BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BELIEFGUARD_SERVICES_DIR="$<TARGET_FILE_DIR:beliefguard-belief>")
  add_dependencies(step_latency_bench beliefguard-belief beliefguard-planner beliefguard-arbiter)
  if(BELIEFGUARD_BUILD_TESTS)
    # Smoke run so the benchmark cannot rot: 50 steps per vendor and a short ddsperf; it asserts that
    # every step completed and every process exited 0, never a timing (domains 104–107).
    add_test(NAME step_latency_smoke
      COMMAND ${BELIEFGUARD_TEST_LAUNCHER} $<TARGET_FILE:step_latency_bench> --steps=50 --domain-base=104 --ddsperf-seconds=1)
    set_tests_properties(step_latency_smoke PROPERTIES TIMEOUT 600 LABELS "bench")
  endif()
endif()

# Teams of six and ten (issue 13): decisions by the factored search against enumeration, the belief
# update per cell·robot, and the whole in-process step of the 12×12 case study.
add_executable(team_bench team_bench.cpp)
target_link_libraries(team_bench PRIVATE beliefguard_config benchmark::benchmark beliefguard_flags)
target_compile_definitions(team_bench PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
