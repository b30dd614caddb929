# libFuzzer targets, one per reader of outside input (fuzz/README.md). Built only in a
# BELIEFGUARD_FUZZ tree (the `fuzz` preset: clang++, -fsanitize=fuzzer,address,undefined); each links
# the one library it reads with, never DDS, so the whole tree is a few dozen objects.
set(services ${PROJECT_SOURCE_DIR}/services)

function(beliefguard_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} beliefguard_flags)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # The targets that need a model read one of the CLI tests' fixtures at start-up.
  target_compile_definitions(${name} PRIVATE
    BELIEFGUARD_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY BELIEFGUARD_FUZZERS ${name})
endfunction()

beliefguard_fuzzer(fuzz_pomdp SOURCES fuzz_pomdp.cpp LIBS beliefguard_pomdp)
beliefguard_fuzzer(fuzz_dpomdp SOURCES fuzz_dpomdp.cpp LIBS beliefguard_dpomdp)
beliefguard_fuzzer(fuzz_safety_spec SOURCES fuzz_safety_spec.cpp LIBS beliefguard_config)
beliefguard_fuzzer(fuzz_scenario SOURCES fuzz_scenario.cpp LIBS beliefguard_config)
beliefguard_fuzzer(fuzz_trace SOURCES fuzz_trace.cpp ${services}/cli/trace_reader.cpp
  LIBS beliefguard_io)
target_include_directories(fuzz_trace PRIVATE ${services}/cli)
# The decision log lives in beliefguard_runtime, which also holds the node loop and the transport
# factory: compile just the two sources its reader is made of.
beliefguard_fuzzer(fuzz_decision_log
  SOURCES fuzz_decision_log.cpp ${services}/runtime/decision_log_format.cpp
    ${services}/runtime/json_text.cpp
  LIBS beliefguard_math beliefguard_transport nlohmann_json::nlohmann_json)
target_include_directories(fuzz_decision_log PRIVATE ${services}/runtime)
beliefguard_fuzzer(fuzz_status_line SOURCES fuzz_status_line.cpp LIBS beliefguard_transport)
beliefguard_fuzzer(fuzz_receipt SOURCES fuzz_receipt.cpp LIBS beliefguard_transport)

get_property(fuzzers GLOBAL PROPERTY BELIEFGUARD_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})
