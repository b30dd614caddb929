# Robot agent and world simulator: a library each (driven in tests over the in-memory transport)
# and an executable each. Added from services/CMakeLists.txt, which defines the helpers used here.
add_library(beliefguard_agent_node STATIC agent/agent_node.cpp)
target_include_directories(beliefguard_agent_node PUBLIC agent)
target_link_libraries(beliefguard_agent_node PUBLIC beliefguard_runtime PRIVATE beliefguard_flags)

add_library(beliefguard_world_node STATIC world/world_node.cpp)
target_include_directories(beliefguard_world_node PUBLIC world)
target_link_libraries(beliefguard_world_node PUBLIC beliefguard_runtime PRIVATE beliefguard_flags)

beliefguard_service_executable(beliefguard-agent agent/main.cpp beliefguard_agent_node)
beliefguard_service_executable(beliefguard-world world/main.cpp beliefguard_world_node)
