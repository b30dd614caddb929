# beliefguard_math: model, belief, barrier, synthesis — standard library and Eigen only.
add_library(beliefguard_math
  src/model/diagnostic.cpp
  src/model/joint_space.cpp
  src/model/mpomdp.cpp
  src/model/model_builder.cpp
  src/belief/belief_filter.cpp
  src/barrier/barrier.cpp
  src/synthesis/synthesis.cpp
  src/synthesis/flat_oracle.cpp
)
target_include_directories(beliefguard_math PUBLIC include)
target_link_libraries(beliefguard_math PUBLIC Eigen3::Eigen PRIVATE beliefguard_flags)

# beliefguard_io: the .pomdp and .dpomdp parsers (standard library only, on top of the model).
add_library(beliefguard_io
  src/io/number.cpp
  src/io/model_loader.cpp
  src/io/pomdp_parser.cpp
  src/io/dpomdp_parser.cpp
)
target_include_directories(beliefguard_io PUBLIC include PRIVATE src/io)
target_link_libraries(beliefguard_io PUBLIC beliefguard_math PRIVATE beliefguard_flags)

# beliefguard_config: safety spec files (YAML); kept out of the maths so that stays Eigen-only.
add_library(beliefguard_config
  src/config/safety_spec.cpp
)
target_include_directories(beliefguard_config PUBLIC include)
target_link_libraries(beliefguard_config PUBLIC beliefguard_math PRIVATE yaml-cpp beliefguard_flags)
