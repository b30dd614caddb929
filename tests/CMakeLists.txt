include(GoogleTest)

# One executable per test file, so a broken suite does not hide the others.
# Every test runs in a network namespace of its own where the machine permits it (see the script):
# another test suite running at the same time on the same domain ids cannot join its missions.
set(BELIEFGUARD_TEST_LAUNCHER ${CMAKE_CURRENT_SOURCE_DIR}/support/own-network.sh CACHE INTERNAL "")

function(beliefguard_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # gtest_discover_tests runs the tests (and the listing) through the target's emulator.
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR ${BELIEFGUARD_TEST_LAUNCHER})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    BELIEFGUARD_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    BELIEFGUARD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    BELIEFGUARD_CLI_PATH="$<TARGET_FILE:beliefguard>")
  # support/cli_runner.hpp starts processes through the process group.
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} beliefguard_process_group GTest::gtest GTest::gtest_main
    beliefguard_flags)
  set(labels unit)
  if(name STREQUAL "property_test")
    set(labels property)
  elseif(name STREQUAL "soak_test")
    set(labels soak)
  elseif(name STREQUAL "team_process_test")
    set(labels teams)
  endif()
  set(serial FALSE)
  if(name STREQUAL "soak_test")
    set(serial TRUE)  # its faults' timing must not compete with another real-process test
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS "${labels}" RUN_SERIAL ${serial}
    ENVIRONMENT "${ARG_ENVIRONMENT}")
endfunction()

set(unit ${CMAKE_CURRENT_SOURCE_DIR}/unit)
beliefguard_test(model_test
  SOURCES ${unit}/model/joint_space_test.cpp ${unit}/model/model_builder_test.cpp
  LIBS beliefguard_math)
beliefguard_test(pomdp_parser_test
  SOURCES ${unit}/io/pomdp_parser_test.cpp ${unit}/io/pomdp_conformance_test.cpp
  LIBS beliefguard_pomdp)
beliefguard_test(dpomdp_parser_test
  SOURCES ${unit}/io/dpomdp_parser_test.cpp ${unit}/io/dpomdp_conformance_test.cpp
  LIBS beliefguard_dpomdp)
# The model readers' resource bounds and message quoting (issue 11 item 5, fuzz/README.md).
beliefguard_test(input_bounds_test
  SOURCES ${unit}/io/input_bounds_test.cpp
  LIBS beliefguard_io)
beliefguard_test(belief_filter_test
  SOURCES ${unit}/belief/belief_filter_test.cpp ${unit}/belief/reference_trace_test.cpp
  LIBS beliefguard_io nlohmann_json::nlohmann_json)
beliefguard_test(barrier_test
  SOURCES ${unit}/barrier/barrier_test.cpp
  LIBS beliefguard_math)
beliefguard_test(synthesis_test
  SOURCES ${unit}/synthesis/synthesis_test.cpp ${unit}/synthesis/flat_oracle_test.cpp
          ${unit}/synthesis/theorem1_test.cpp ${unit}/synthesis/fallback_policy_test.cpp
          ${unit}/synthesis/factored_search_test.cpp
  LIBS beliefguard_io)
beliefguard_test(safety_spec_test
  SOURCES ${unit}/config/safety_spec_test.cpp
  LIBS beliefguard_config beliefguard_io)
beliefguard_test(grid_test
  SOURCES ${unit}/grid/grid_map_test.cpp ${unit}/grid/grid_model_test.cpp ${unit}/grid/grid_brute_force_test.cpp
          ${unit}/grid/grid_oracle_test.cpp
  LIBS beliefguard_mission)
beliefguard_test(sim_test
  SOURCES ${unit}/grid/nominal_planner_test.cpp ${unit}/sim/mission_test.cpp ${unit}/config/scenario_test.cpp
          ${unit}/sim/mission_model_test.cpp ${unit}/sim/factored_mission_test.cpp
  LIBS beliefguard_config)
beliefguard_test(evaluation_test
  SOURCES ${unit}/sim/evaluation_test.cpp
  LIBS beliefguard_config)
# Seeded Monte Carlo properties of the case study (200 worlds each): labelled so the sanitizer
# run, ~20× slower, can leave them to the optimised build.
beliefguard_test(property_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/property/grid_safety_test.cpp
  LIBS beliefguard_config)
target_compile_definitions(property_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
beliefguard_test(transport_test
  SOURCES ${unit}/transport/memory_transport_test.cpp ${unit}/transport/security_test.cpp
          ${unit}/transport/ros_names_test.cpp ${unit}/transport/process_names_test.cpp
  LIBS beliefguard_transport)
beliefguard_test(interface_files_test SOURCES ${unit}/transport/interface_files_test.cpp LIBS beliefguard_transport)
target_compile_definitions(interface_files_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
beliefguard_test(cli_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_conformance_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/simulate_cli_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/evaluate_cli_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_log_cli_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/keys_cli_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_arguments_cli_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/shield_online_cli_test.cpp
  LIBS beliefguard_io nlohmann_json::nlohmann_json)
# It also runs every service executable with bad arguments (each must refuse them, exit 2).
if(TARGET beliefguard-world)
  add_dependencies(cli_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)
endif()

beliefguard_test(fault_plan_test
  SOURCES ${unit}/cli/fault_plan_test.cpp ${PROJECT_SOURCE_DIR}/services/cli/fault_plan.cpp
  LIBS beliefguard_transport)
target_include_directories(fault_plan_test PRIVATE ${PROJECT_SOURCE_DIR}/services/cli)
beliefguard_test(trace_reader_test
  SOURCES ${unit}/cli/trace_reader_test.cpp ${PROJECT_SOURCE_DIR}/services/cli/trace_reader.cpp
  LIBS beliefguard_math)
target_include_directories(trace_reader_test PRIVATE ${PROJECT_SOURCE_DIR}/services/cli)
beliefguard_test(run_report_test
  SOURCES ${unit}/cli/run_report_test.cpp ${PROJECT_SOURCE_DIR}/services/cli/run_report.cpp
          ${PROJECT_SOURCE_DIR}/services/cli/fault_plan.cpp
  LIBS beliefguard_runtime nlohmann_json::nlohmann_json)
target_include_directories(run_report_test PRIVATE ${PROJECT_SOURCE_DIR}/services/cli)
beliefguard_test(process_group_test SOURCES ${unit}/services/process_group_test.cpp)
# The options every command line shares (services/runtime/option_checks).
beliefguard_test(option_checks_test SOURCES ${unit}/services/option_checks_test.cpp LIBS beliefguard_option_checks)
beliefguard_test(decision_log_format_test
  SOURCES ${unit}/services/decision_log_format_test.cpp
  LIBS beliefguard_runtime)
# The arbiter's parts, each alone (services/arbiter).
beliefguard_test(arbiter_parts_test
  SOURCES ${unit}/services/step_inputs_test.cpp ${unit}/services/agent_liveness_test.cpp
    ${unit}/services/belief_safety_count_test.cpp ${unit}/services/decision_journal_test.cpp
    ${unit}/services/ros_views_test.cpp
  LIBS beliefguard_arbiter_service beliefguard_config)
beliefguard_test(teardown_watchdog_test
  SOURCES ${unit}/services/teardown_watchdog_test.cpp ${unit}/services/incarnation_watch_test.cpp
    ${unit}/services/control_plane_test.cpp ${unit}/services/status_line_test.cpp
  LIBS beliefguard_process)

# The distributed mission's integration tests (tests/integration/CMakeLists.txt).
add_subdirectory(integration)

# The DDS transports over loopback (each test its own domain id, 40–79): both vendors and across them.
add_executable(dds_transport_test ${CMAKE_CURRENT_SOURCE_DIR}/integration/dds_transport_test.cpp)
target_compile_definitions(dds_transport_test PRIVATE BELIEFGUARD_QOS_DIR="${PROJECT_SOURCE_DIR}/deploy/qos")
# The test is itself a raw Cyclone and Fast DDS participant (ROS-default readers/writers, built-in
# topics).
target_link_libraries(dds_transport_test PRIVATE beliefguard_dds beliefguard_dds_cyclonedds_types
  beliefguard_dds_fastdds_types GTest::gtest GTest::gtest_main beliefguard_flags fastrtps)
# It also compares the transports' built-in QoS (common/transport/*qos*) with the shipped profiles.
target_include_directories(dds_transport_test PRIVATE ${PROJECT_SOURCE_DIR}/common/transport
  ${PROJECT_SOURCE_DIR}/tests/support)
set(dds_test_env "")
if(BELIEFGUARD_SANITIZE)
  # libfastrtps 2.9 itself deletes RTPSWriter objects through a base pointer of the wrong size
  # (~RTPSWriter, in delete_contained_entities): only that ASan check is off, only for this test.
  set(dds_test_env "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()
set_target_properties(dds_transport_test PROPERTIES CROSSCOMPILING_EMULATOR ${BELIEFGUARD_TEST_LAUNCHER})
gtest_discover_tests(dds_transport_test DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 30 LABELS "integration" ENVIRONMENT "${dds_test_env}")

# find_package(beliefguard) from an installed tree: the example built and run against it. Not under
# a sanitizer: its instrumented static libraries need the sanitizer's runtime to link.
if(NOT BELIEFGUARD_SANITIZE)
  add_test(NAME installed_library_example
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(installed_library_example PROPERTIES LABELS "unit;install" TIMEOUT 600)
endif()
