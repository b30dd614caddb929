# Integration tests of the distributed mission: every service in one process over the in-memory
# transport, and (with the DDS transports) real processes through `beliefguard run`.
beliefguard_test(services_memory_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/services_memory_test.cpp
  LIBS beliefguard_belief_service beliefguard_planner_service beliefguard_arbiter_service beliefguard_agent_node
       beliefguard_world_node beliefguard_config)
target_compile_definitions(services_memory_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Belief replication in one process: re-publishing, catching up from a snapshot, a late replica.
beliefguard_test(replication_memory_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/replication_memory_test.cpp
  LIBS beliefguard_belief_service beliefguard_planner_service beliefguard_arbiter_service beliefguard_agent_node
       beliefguard_world_node beliefguard_config)
target_compile_definitions(replication_memory_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Real processes through `beliefguard run`, over each vendor and across them (needs beliefguard_dds).
if(TARGET beliefguard_dds)
  # The spawned Fast DDS processes inherit the test's environment: under ASan they need the same
  # narrow exception as dds_transport_test (libfastrtps 2.9's own ~RTPSWriter size mismatch).
  set(process_test_env "")
  if(BELIEFGUARD_SANITIZE)
    set(process_test_env "ASAN_OPTIONS=new_delete_type_mismatch=0")
  endif()
  beliefguard_test(mission_process_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mission_process_test.cpp
    LIBS beliefguard_dds beliefguard_config nlohmann_json::nlohmann_json
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(mission_process_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(mission_process_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  # The launcher spawns these (ctest TIMEOUT 900 from beliefguard_test, the launcher stops at 90 s).
  add_dependencies(mission_process_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)

  # What ROS 2 tools (plain participants of both vendors) see of a mission (domains 224, 225).
  beliefguard_test(ros_tools_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ros_tools_test.cpp
    LIBS beliefguard_dds beliefguard_dds_cyclonedds_types beliefguard_dds_fastdds_types beliefguard_config
      nlohmann_json::nlohmann_json fastrtps
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(ros_tools_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BELIEFGUARD_QOS_DIR="${PROJECT_SOURCE_DIR}/deploy/qos")
  add_dependencies(ros_tools_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)

  # run_node answering on each vendor's delivery thread, in this process (domains 160–174).
  beliefguard_test(answer_in_callback_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/answer_in_callback_test.cpp
    LIBS beliefguard_dds beliefguard_runtime
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(answer_in_callback_test PRIVATE BELIEFGUARD_QOS_DIR="${PROJECT_SOURCE_DIR}/deploy/qos")

  # A team of ten over every vendor, through a replica kill (domains 190–192; label `teams`: left
  # out of the sanitizer run).
  beliefguard_test(team_process_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/team_process_test.cpp
    LIBS beliefguard_dds beliefguard_config nlohmann_json::nlohmann_json)
  target_compile_definitions(team_process_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(team_process_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)

  # Your model over DDS: run --model equals shield --closed-loop, per vendor (domains 90–95, 100–132).
  beliefguard_test(flat_mission_process_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/flat_mission_process_test.cpp
    LIBS beliefguard_dds beliefguard_config nlohmann_json::nlohmann_json
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(flat_mission_process_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(flat_mission_process_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)

  # DDS Security on the transports, per vendor and across (domains 200–211): a keyring from the CLI.
  beliefguard_test(secure_transport_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/secure_transport_test.cpp
    LIBS beliefguard_dds beliefguard_runtime
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(secure_transport_test PRIVATE BELIEFGUARD_QOS_DIR="${PROJECT_SOURCE_DIR}/deploy/qos")
  add_dependencies(secure_transport_test beliefguard)

  # The launcher as a user drives it: --fault, Ctrl-C; `beliefguard watch`.
  beliefguard_test(launcher_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.cpp
    LIBS beliefguard_config beliefguard_runtime nlohmann_json::nlohmann_json
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(launcher_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(launcher_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  add_dependencies(launcher_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)
  # Hot standby and state transfer with real processes: the owner killed, a replica restarted and one
  # started late (domains 130–149); a test participant reads the belief and status topics.
  beliefguard_test(replication_process_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/replication_process_test.cpp
    LIBS beliefguard_config beliefguard_dds beliefguard_runtime beliefguard_world_node nlohmann_json::nlohmann_json
    ENVIRONMENT "${process_test_env}")
  target_compile_definitions(replication_process_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(replication_process_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  add_dependencies(replication_process_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)
endif()

# Multi-host: deploy/netns/run.sh puts every process in its own network namespace, each vendor and mixed,
# with multicast and with unicast peers only (domains 110–115). Needs root for `ip netns add` and skips
# itself, saying why, where that is refused. Label "multihost" (ctest -L multihost); about 30 s a run.
if(TARGET beliefguard_dds)
  add_executable(multihost_test ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.cpp)
  target_include_directories(multihost_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(multihost_test PRIVATE
    BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BELIEFGUARD_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    BELIEFGUARD_CLI_PATH="$<TARGET_FILE:beliefguard>")
  target_link_libraries(multihost_test PRIVATE beliefguard_config beliefguard_process_group
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main beliefguard_flags)
  add_dependencies(multihost_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)
  set_target_properties(multihost_test PROPERTIES CROSSCOMPILING_EMULATOR ${BELIEFGUARD_TEST_LAUNCHER})
  gtest_discover_tests(multihost_test DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 400 LABELS "multihost" ENVIRONMENT "${process_test_env}")
endif()

# The soak (issue 5): 10 000 steps with random kill -9 / restart faults (label soak; the ASan preset
# leaves it out with the property tests).
if(TARGET beliefguard_dds)
  beliefguard_test(soak_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/soak_test.cpp
    LIBS nlohmann_json::nlohmann_json)
  target_include_directories(soak_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  add_dependencies(soak_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)
endif()

# deploy/docker/compose.yml is generated from deploy/netns/topology.conf: the committed file must be in step.
add_test(NAME compose_in_step COMMAND ${PROJECT_SOURCE_DIR}/deploy/docker/gen-compose.sh --check)
set_tests_properties(compose_in_step PROPERTIES TIMEOUT 30 LABELS "unit")

# Faults (issue 5): in one process over the in-memory transport, and real processes through
# `beliefguard run --fault` over DDS (domain ids 150–179).
beliefguard_test(faults_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/faults_test.cpp
  LIBS beliefguard_belief_service beliefguard_planner_service beliefguard_arbiter_service beliefguard_agent_node
       beliefguard_world_node beliefguard_config nlohmann_json::nlohmann_json
  ENVIRONMENT "${process_test_env}")
target_compile_definitions(faults_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BELIEFGUARD_QOS_DIR="${PROJECT_SOURCE_DIR}/deploy/qos")
target_include_directories(faults_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
if(TARGET beliefguard_dds)
  target_compile_definitions(faults_test PRIVATE BELIEFGUARD_FAULTS_WITH_DDS=1)
  add_dependencies(faults_test beliefguard beliefguard-world beliefguard-agent beliefguard-belief
    beliefguard-planner beliefguard-arbiter)
endif()
