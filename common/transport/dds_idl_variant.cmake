# Writes idlc's input from a ROS 2-named IDL file: the structs wrapped in `module dds_` and suffixed `_`,
# and every reference to another ROS 2 type (`pkg::msg::Name`) renamed alike, so Cyclone registers the
# same type names as fastddsgen -typeros2 (docs/design.md §4). Run with cmake -P.
# Inputs: IN (the .idl), OUT (the variant to write).
file(READ "${IN}" text)
string(REGEX REPLACE "module msg {" "module msg { module dds_ {" text "${text}")
string(REGEX REPLACE "([A-Za-z0-9_]+)::msg::([A-Za-z0-9_]+)" "\\1::msg::dds_::\\2_" text "${text}")
string(REGEX REPLACE "struct ([A-Za-z0-9_]+) {" "struct \\1_ {" text "${text}")
# One more closing brace for the inserted module (braces only need to balance), inside the include
# guard when the file has one.
string(FIND "${text}" "#endif" guard_end REVERSE)
if(guard_end EQUAL -1)
  string(APPEND text "};\n")
else()
  string(SUBSTRING "${text}" 0 ${guard_end} head)
  string(SUBSTRING "${text}" ${guard_end} -1 tail)
  set(text "${head}};\n${tail}")
endif()
file(WRITE "${OUT}.tmp" "${text}")
# Leave the file untouched when nothing changed, so idlc and the compiler do not rerun.
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUT}.tmp" "${OUT}")
file(REMOVE "${OUT}.tmp")
