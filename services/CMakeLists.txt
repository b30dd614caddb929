add_executable(beliefguard
  cli/main.cpp
  cli/trace_reader.cpp
  cli/commands.cpp
  cli/simulate_command.cpp
  cli/evaluate_command.cpp
)
target_include_directories(beliefguard PRIVATE cli)
target_link_libraries(beliefguard PRIVATE beliefguard_io beliefguard_config beliefguard_runtime CLI11::CLI11
  beliefguard_flags)

# --- The distributed mission (docs/design.md §3): service libraries (transport-agnostic, testable over the
# in-memory transport) and one executable per process. Executables land beside `beliefguard` so
# the launcher finds them next to itself.
find_package(spdlog REQUIRED)

add_library(beliefguard_runtime STATIC
  runtime/mission_codec.cpp
  runtime/status.cpp
  runtime/node.cpp
  runtime/json_text.cpp
  runtime/decision_log_format.cpp
  runtime/transport_factory.cpp
  runtime/keyring.cpp
)
target_include_directories(beliefguard_runtime PUBLIC runtime)
target_link_libraries(beliefguard_runtime PUBLIC beliefguard_mission beliefguard_transport
  nlohmann_json::nlohmann_json PRIVATE beliefguard_flags)
# OFF builds the services over the in-memory transport only (their --dds then refuses to start).
option(BELIEFGUARD_SERVICES_DDS "Link the service processes with beliefguard_dds when it exists" ON)
if(TARGET beliefguard_dds AND BELIEFGUARD_SERVICES_DDS)
  target_link_libraries(beliefguard_runtime PUBLIC beliefguard_dds)
  target_compile_definitions(beliefguard_runtime PRIVATE BELIEFGUARD_HAVE_DDS=1)
endif()

# Child processes in one process group (spawn, reap, stop, memory): the launcher, the step-latency
# bench and the tests' process helpers share it, so it links nothing but the standard library.
add_library(beliefguard_process_group STATIC runtime/process_group.cpp runtime/memory_growth.cpp)
target_include_directories(beliefguard_process_group PUBLIC runtime)
target_link_libraries(beliefguard_process_group PRIVATE beliefguard_flags)

# The option checks every command line shares (whole numbers, files, destinations): the CLI and every
# service main.
add_library(beliefguard_option_checks STATIC runtime/option_checks.cpp)
target_include_directories(beliefguard_option_checks PUBLIC runtime)
target_link_libraries(beliefguard_option_checks PUBLIC CLI11::CLI11 PRIVATE beliefguard_transport beliefguard_flags)

# The executables' shared main() plumbing (flags, spdlog logger, signals).
add_library(beliefguard_process STATIC runtime/process_main.cpp)
target_link_libraries(beliefguard_process PUBLIC beliefguard_runtime beliefguard_config beliefguard_option_checks
  CLI11::CLI11 spdlog::spdlog PRIVATE beliefguard_flags)

add_library(beliefguard_belief_service STATIC belief/belief_service.cpp)
target_include_directories(beliefguard_belief_service PUBLIC belief)
target_link_libraries(beliefguard_belief_service PUBLIC beliefguard_runtime PRIVATE beliefguard_flags)

add_library(beliefguard_planner_service STATIC planner/planner_service.cpp)
target_include_directories(beliefguard_planner_service PUBLIC planner)
target_link_libraries(beliefguard_planner_service PUBLIC beliefguard_runtime PRIVATE beliefguard_flags)

add_library(beliefguard_arbiter_service STATIC arbiter/arbiter_service.cpp arbiter/ros_views.cpp arbiter/decision_log.cpp
  arbiter/step_inputs.cpp arbiter/agent_liveness.cpp arbiter/belief_safety_count.cpp
  arbiter/decision_journal.cpp)
target_include_directories(beliefguard_arbiter_service PUBLIC arbiter)
target_link_libraries(beliefguard_arbiter_service PUBLIC beliefguard_runtime PRIVATE beliefguard_flags)

function(beliefguard_service_executable name source lib)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${lib} beliefguard_process beliefguard_flags)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/services)
endfunction()
beliefguard_service_executable(beliefguard-belief belief/main.cpp beliefguard_belief_service)
beliefguard_service_executable(beliefguard-planner planner/main.cpp beliefguard_planner_service)
beliefguard_service_executable(beliefguard-arbiter arbiter/main.cpp beliefguard_arbiter_service)

# agents/ (robot agents, the world) sit beside services/ in the layout but build with it.
add_subdirectory(${PROJECT_SOURCE_DIR}/agents ${PROJECT_BINARY_DIR}/agents)

# `beliefguard run` (the launcher) lives in the CLI; it replays the decision log with the mission engine.
target_sources(beliefguard PRIVATE cli/run_command.cpp cli/supervisor.cpp cli/run_report.cpp cli/fault_plan.cpp
  cli/decision_log_check.cpp cli/watch_command.cpp)
target_link_libraries(beliefguard PRIVATE nlohmann_json::nlohmann_json beliefguard_process_group
  beliefguard_option_checks)
target_sources(beliefguard PRIVATE cli/placement.cpp)
# `beliefguard keys`: the mission's DDS Security material, made with libcrypto.
find_package(OpenSSL REQUIRED)
target_sources(beliefguard PRIVATE cli/keys_command.cpp cli/pki.cpp)
target_link_libraries(beliefguard PRIVATE OpenSSL::Crypto)
target_compile_definitions(beliefguard PRIVATE BELIEFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
