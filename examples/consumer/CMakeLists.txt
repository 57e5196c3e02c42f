# A project outside Horizon's tree that uses the installed package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/where/horizon/is/installed
cmake_minimum_required(VERSION 3.25)
project(horizon_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(horizon 0.2 REQUIRED)
add_executable(roll_pitch roll_pitch.cpp)
target_link_libraries(roll_pitch PRIVATE horizon::horizon horizon::io)
