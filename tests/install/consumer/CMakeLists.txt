# A game-engine-like consumer of an installed deixis: find_package and the
# header-only targets, nothing else.
cmake_minimum_required(VERSION 3.16)
project(deixis_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(deixis REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE deixis::engine deixis::weights deixis::ik)
