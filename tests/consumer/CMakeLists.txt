# A stand-in for robot control software: links slamlab::core from an installed package and
# nothing else of slamlab (no Cairo, no JSON).
cmake_minimum_required(VERSION 3.22)
project(slamlab_consumer LANGUAGES CXX)
find_package(slamlab 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE slamlab::core)
