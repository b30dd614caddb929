# beliefguard_math: the paper's maths — model, belief, barrier, synthesis; standard library and
# Eigen only.
add_library(beliefguard_math
  src/model/diagnostic.cpp
  src/model/joint_space.cpp
  src/model/mpomdp.cpp
  src/model/model_builder.cpp
  src/belief/belief_filter.cpp
  src/barrier/barrier.cpp
  src/synthesis/synthesis.cpp
  src/synthesis/factored_search.cpp
  src/synthesis/fallback_policy.cpp
  src/synthesis/flat_oracle.cpp
)
# The installed tree has the public headers under include/ (see the install rules below).
target_include_directories(beliefguard_math PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(beliefguard_math PUBLIC Eigen3::Eigen Threads::Threads PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)

# beliefguard_mission: the case study (grid/: map, factored belief, GridOracle, nominal planner)
# and the one mission engine over grid and flat models (sim/: truth, closed loop, replay, audit,
# pictures, evaluation), on top of the maths.
add_library(beliefguard_mission
  src/grid/grid_map.cpp
  src/grid/grid_model.cpp
  src/grid/grid_oracle.cpp
  src/grid/nominal_planner.cpp
  src/sim/belief_safety_audit.cpp
  src/sim/grid_step.cpp
  src/sim/flat_mission.cpp
  src/sim/flat_mission_model.cpp
  src/sim/grid_mission_model.cpp
  src/sim/grid_truth.cpp
  src/sim/mission_model.cpp
  src/sim/mission.cpp
  src/sim/mission_svg.cpp
  src/sim/evaluation.cpp
)
target_link_libraries(beliefguard_mission PUBLIC beliefguard_math PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)

# The .pomdp and .dpomdp parsers (standard library only, on top of the model), one library each
# so either can be built and tested alone; beliefguard_io adds the loader that picks between them.
add_library(beliefguard_io_common STATIC src/io/number.cpp src/io/text_file.cpp)
target_include_directories(beliefguard_io_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src/io>)
target_link_libraries(beliefguard_io_common PUBLIC beliefguard_math PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)

add_library(beliefguard_pomdp STATIC src/io/pomdp_parser.cpp)
target_link_libraries(beliefguard_pomdp PUBLIC beliefguard_io_common PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)

add_library(beliefguard_dpomdp STATIC src/io/dpomdp_parser.cpp)
target_link_libraries(beliefguard_dpomdp PUBLIC beliefguard_io_common PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)

add_library(beliefguard_io STATIC src/io/model_loader.cpp)
target_link_libraries(beliefguard_io PUBLIC beliefguard_pomdp beliefguard_dpomdp PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)

# beliefguard_config: safety spec and scenario files (YAML), kept out of the maths so that stays
# Eigen-only, and the mission loader over them and the model parsers.
add_library(beliefguard_config
  src/config/safety_spec.cpp
  src/config/scenario.cpp
  src/config/mission_loader.cpp
)
target_include_directories(beliefguard_config PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(beliefguard_config PUBLIC beliefguard_mission beliefguard_io PRIVATE yaml-cpp $<BUILD_INTERFACE:beliefguard_flags>)

# beliefguard::core, what find_package(beliefguard) gives a program of its own: models, parsers,
# belief, barriers, the three algorithms, specs and the mission engine; no DDS (docs/library.md).
add_library(beliefguard_core INTERFACE)
target_link_libraries(beliefguard_core INTERFACE beliefguard_config beliefguard_io beliefguard_mission
  beliefguard_math)
configure_file(src/version.hpp.in ${PROJECT_BINARY_DIR}/generated/include/beliefguard/version.hpp @ONLY)

set(core_libraries beliefguard_math beliefguard_mission beliefguard_io_common beliefguard_pomdp
  beliefguard_dpomdp beliefguard_io beliefguard_config beliefguard_core)
foreach(lib IN LISTS core_libraries)
  string(REPLACE "beliefguard_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name})
endforeach()
install(TARGETS ${core_libraries} EXPORT beliefguardTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The transport headers stay out: the installed library has no DDS in it.
foreach(part model belief barrier synthesis io config sim grid)
  install(DIRECTORY include/beliefguard/${part} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beliefguard)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/include/beliefguard/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beliefguard)
set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/beliefguard)
install(EXPORT beliefguardTargets NAMESPACE beliefguard:: DESTINATION ${package_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/beliefguardConfig.cmake.in
  ${PROJECT_BINARY_DIR}/beliefguardConfig.cmake INSTALL_DESTINATION ${package_dir})
# 0.x: a new minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/beliefguardConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/beliefguardConfig.cmake
  ${PROJECT_BINARY_DIR}/beliefguardConfigVersion.cmake DESTINATION ${package_dir})

# beliefguard_transport: the transport interface, receipt validation and the in-memory transport
# (standard library only). The vendor transports (Fast DDS, Cyclone DDS) live in transport/ beside it.
add_library(beliefguard_transport STATIC
  src/transport/transport_common.cpp
  src/transport/memory_transport.cpp
  src/transport/ros_names.cpp
  src/transport/ros_messages.cpp
  src/transport/security.cpp
  src/transport/status_line.cpp
)
target_include_directories(beliefguard_transport PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(beliefguard_transport PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:beliefguard_flags>)
if(NOT BELIEFGUARD_FUZZ)  # the fuzzers test receipt(), not the vendors
  add_subdirectory(transport)
endif()
