# A user's robot program: finds the installed FRI and POSIX components and links their targets.
cmake_minimum_required(VERSION 3.25)
project(coop_consumer_fri LANGUAGES CXX)
find_package(coop 0.1 REQUIRED COMPONENTS fri posix)
add_executable(coop_consumer_fri main.cpp)
target_link_libraries(coop_consumer_fri PRIVATE coop::hal_fri_posix coop::hal_posix)
