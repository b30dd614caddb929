# Writes idlc's input from a ROS 2-named IDL file: the structs wrapped in `module dds_` and suffixed `_`,
# so Cyclone registers the same type name as fastddsgen -typeros2 (docs/design.md §4). Run with cmake -P.
# Inputs: IN (the .idl), OUT (the variant to write).
file(READ "${IN}" text)
string(REGEX REPLACE "module msg {" "module msg { module dds_ {" text "${text}")
string(REGEX REPLACE "struct ([A-Za-z0-9_]+) {" "struct \\1_ {" text "${text}")
# One more closing brace for the inserted module: braces only need to balance.
string(APPEND text "};\n")
file(WRITE "${OUT}.tmp" "${text}")
# Leave the file untouched when nothing changed, so idlc and the compiler do not rerun.
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUT}.tmp" "${OUT}")
file(REMOVE "${OUT}.tmp")
