add_executable(beliefguard
  cli/main.cpp
  cli/json_out.cpp
  cli/trace_reader.cpp
  cli/commands.cpp
  cli/simulate_command.cpp
  cli/evaluate_command.cpp
)
target_include_directories(beliefguard PRIVATE cli)
target_link_libraries(beliefguard PRIVATE beliefguard_io beliefguard_config CLI11::CLI11 beliefguard_flags)
