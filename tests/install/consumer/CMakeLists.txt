# A user's project: finds an installed coop with find_package and links coop::core.
cmake_minimum_required(VERSION 3.25)
project(coop_consumer LANGUAGES CXX)
find_package(coop 0.1 REQUIRED)
add_executable(coop_consumer main.cpp)
target_link_libraries(coop_consumer PRIVATE coop::core)
