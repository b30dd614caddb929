# Integration tests of the distributed mission: every service in one process over the in-memory
# transport, and (with the DDS transports) real processes through `beliefguard run`.
beliefguard_test(services_memory_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/services_memory_test.cpp
  LIBS beliefguard_belief_service beliefguard_planner_service beliefguard_arbiter_service beliefguard_agent_node
       beliefguard_world_node beliefguard_config)
target_compile_definitions(services_memory_test PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
