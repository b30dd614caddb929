# Built against an installed beliefguard (cmake -DCMAKE_PREFIX_PATH=PREFIX), never the source tree.
cmake_minimum_required(VERSION 3.16)
project(shield_step LANGUAGES CXX)

find_package(beliefguard 0.1 REQUIRED)
message(STATUS "beliefguard ${beliefguard_VERSION} from ${beliefguard_DIR}")

add_executable(shield_step main.cpp)
target_compile_features(shield_step PRIVATE cxx_std_20)
target_link_libraries(shield_step PRIVATE beliefguard::core)
