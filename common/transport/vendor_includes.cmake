# Copies generated type files into their folder with the includes of other ROS 2 types rooted at the
# vendor's folder ("std_msgs/msg/Header.h" → "fastdds_types/std_msgs/msg/Header.h"), so one source may
# include both vendors' types of one name. Run with cmake -P.
# Inputs: FROM (the scratch folder), NAMES (its files to copy, comma-separated), PREFIX (the vendor's
# folder name), DEST (the folder to write).
string(REPLACE "," ";" names "${NAMES}")
foreach(name IN LISTS names)
  file(READ "${FROM}/${name}" text)
  string(REGEX REPLACE "#include \"([A-Za-z0-9_]+/msg/[A-Za-z0-9_]+\\.h)\"" "#include \"${PREFIX}/\\1\""
         text "${text}")
  file(WRITE "${DEST}/${name}.tmp" "${text}")
  # Untouched when nothing changed, so the compiler does not rerun.
  execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${DEST}/${name}.tmp" "${DEST}/${name}")
  file(REMOVE "${DEST}/${name}.tmp")
endforeach()
