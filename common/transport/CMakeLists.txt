# beliefguard_dds: the Fast DDS and Cyclone DDS transports behind transport.hpp, with the message types
# generated at build time from idl/ by fastddsgen -typeros2 and idlc into separate folders (both write X.h).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
find_program(IDLC idlc REQUIRED)

set(idl_root ${PROJECT_SOURCE_DIR}/idl)
set(idl_files
  beliefguard/msg/Sensing
  beliefguard/msg/Observation
  beliefguard/msg/Belief
  beliefguard/msg/Proposal
  beliefguard/msg/Command
  beliefguard/msg/Actuation
  beliefguard/msg/Clock
  beliefguard/msg/Heartbeat
  std_msgs/msg/String
)
# ROS 2's own types that the project writes for ROS 2 tools (the map, the interventions, diagnostics),
# with every type they contain: each is generated once, and the others include its header.
set(ros_idl_files
  builtin_interfaces/msg/Time
  builtin_interfaces/msg/Duration
  std_msgs/msg/Header
  std_msgs/msg/ColorRGBA
  geometry_msgs/msg/Point
  geometry_msgs/msg/Vector3
  geometry_msgs/msg/Quaternion
  geometry_msgs/msg/Pose
  nav_msgs/msg/MapMetaData
  nav_msgs/msg/OccupancyGrid
  sensor_msgs/msg/CompressedImage
  visualization_msgs/msg/UVCoordinate
  visualization_msgs/msg/MeshFile
  visualization_msgs/msg/Marker
  visualization_msgs/msg/MarkerArray
  diagnostic_msgs/msg/KeyValue
  diagnostic_msgs/msg/DiagnosticStatus
  diagnostic_msgs/msg/DiagnosticArray
)
set(ros_idl_sources)
foreach(idl IN LISTS ros_idl_files)
  list(APPEND ros_idl_sources ${PROJECT_SOURCE_DIR}/idl/${idl}.idl)
endforeach()

# Both generators write <Name>.h: the vendor folder is part of every include path
# ("fastdds_types/beliefguard/msg/Belief.h", "cyclonedds_types/beliefguard/msg/Belief.h"). Each generator
# runs in a scratch folder; vendor_includes.cmake copies the file's own outputs out with the includes of
# the types it contains rooted alike.
set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_fastdds ${gen_root}/fastdds_types)
set(gen_cyclone ${gen_root}/cyclonedds_types)
set(fastdds_sources)
set(cyclone_sources)
set(scratch_root ${gen_root}/scratch)
set(cyclone_variants)
foreach(idl IN LISTS ros_idl_files)
  list(APPEND cyclone_variants ${scratch_root}/cyclonedds/${idl}.idl)
endforeach()
set(vendor_includes ${CMAKE_CURRENT_SOURCE_DIR}/vendor_includes.cmake)
foreach(idl IN LISTS idl_files ros_idl_files)
  get_filename_component(dir ${idl} DIRECTORY)
  get_filename_component(name ${idl} NAME)
  set(src ${idl_root}/${idl}.idl)

  # Fast DDS: -typeros2 registers beliefguard::msg::dds_::<Name>_ while the C++ type stays beliefguard::msg::<Name>.
  set(out ${gen_fastdds}/${dir})
  set(fast_outputs ${out}/${name}.h ${out}/${name}.cxx ${out}/${name}PubSubTypes.h ${out}/${name}PubSubTypes.cxx)
  # fastddsgen also writes every type the file includes: only the file's own are kept.
  set(scratch ${scratch_root}/fastdds/${idl})
  add_custom_command(
    OUTPUT ${fast_outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out} ${scratch}
    COMMAND ${FASTDDSGEN} -typeros2 -replace -I ${idl_root} -d ${scratch} ${src}
    COMMAND ${CMAKE_COMMAND} -DFROM=${scratch} "-DNAMES=${name}.h,${name}.cxx,${name}PubSubTypes.h,${name}PubSubTypes.cxx"
            -DPREFIX=fastdds_types -DDEST=${out} -P ${vendor_includes}
    DEPENDS ${src} ${ros_idl_sources} ${vendor_includes}
    COMMENT "fastddsgen ${idl}.idl"
    VERBATIM)
  list(APPEND fastdds_sources ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)

  # Cyclone DDS: idlc reads a dds_-wrapped variant, so the registered type names agree across vendors.
  set(variant ${scratch_root}/cyclonedds/${idl}.idl)
  get_filename_component(scratch ${variant} DIRECTORY)
  add_custom_command(
    OUTPUT ${variant}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${scratch}
    COMMAND ${CMAKE_COMMAND} -DIN=${src} -DOUT=${variant} -P ${CMAKE_CURRENT_SOURCE_DIR}/dds_idl_variant.cmake
    DEPENDS ${src} ${CMAKE_CURRENT_SOURCE_DIR}/dds_idl_variant.cmake
    COMMENT "dds_ variant of ${idl}.idl"
    VERBATIM)
  set(out ${gen_cyclone}/${dir})
  add_custom_command(
    OUTPUT ${out}/${name}.c ${out}/${name}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${IDLC} -l c -I ${scratch_root}/cyclonedds -o ${scratch} ${variant}
    COMMAND ${CMAKE_COMMAND} -DFROM=${scratch} "-DNAMES=${name}.c,${name}.h"
            -DPREFIX=cyclonedds_types -DDEST=${out} -P ${vendor_includes}
    DEPENDS ${variant} ${cyclone_variants} ${vendor_includes}
    COMMENT "idlc ${idl}.idl"
    VERBATIM)
  list(APPEND cyclone_sources ${out}/${name}.c)
endforeach()

# Generated code is compiled without the project's warning flags (it does not meet -Wconversion) and its
# headers are SYSTEM includes, so -Werror stays on for the code written here.
add_library(beliefguard_dds_fastdds_types STATIC ${fastdds_sources})
target_include_directories(beliefguard_dds_fastdds_types SYSTEM PUBLIC ${gen_root})
target_link_libraries(beliefguard_dds_fastdds_types PUBLIC fastrtps fastcdr)
set_target_properties(beliefguard_dds_fastdds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(beliefguard_dds_cyclonedds_types STATIC ${cyclone_sources})
target_include_directories(beliefguard_dds_cyclonedds_types SYSTEM PUBLIC ${gen_root})
target_link_libraries(beliefguard_dds_cyclonedds_types PUBLIC CycloneDDS::ddsc)
set_target_properties(beliefguard_dds_cyclonedds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(BELIEFGUARD_SANITIZE)
  # The generated code runs inside the instrumented process too: sanitize it without the warnings.
  foreach(t beliefguard_dds_fastdds_types beliefguard_dds_cyclonedds_types)
    target_compile_options(${t} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
  endforeach()
endif()

add_library(beliefguard_dds STATIC
  vendors.cpp
  fastdds/fastdds_transport.cpp
  cyclonedds/cyclonedds_transport.cpp
  qos_file.cpp
  secure_options.cpp
)
target_include_directories(beliefguard_dds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Cyclone DDS loads its DDS Security plugins by path (Debian: libddsc0debian/ beside libddsc).
find_file(CYCLONEDDS_SECURITY_AUTH libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
        /usr/local/lib
  NO_DEFAULT_PATH)
if(CYCLONEDDS_SECURITY_AUTH)
  get_filename_component(cyclone_security_dir ${CYCLONEDDS_SECURITY_AUTH} DIRECTORY)
  target_compile_definitions(beliefguard_dds PRIVATE
    BELIEFGUARD_CYCLONE_SECURITY_DIR="${cyclone_security_dir}")
else()
  message(WARNING "Cyclone DDS security plugins not found: secure Cyclone participants will refuse to start")
endif()
target_link_libraries(beliefguard_dds
  PUBLIC beliefguard_transport
  PRIVATE beliefguard_dds_fastdds_types beliefguard_dds_cyclonedds_types beliefguard_flags)
