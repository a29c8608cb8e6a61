# coop-mjcf: MJCF of the arm(s) from the core's parameters. The writer is a small library so that the tests
# (MuJoCo cross-check) and the simulation reuse it.
add_library(coop_mjcf STATIC mjcf_writer.cpp)
target_include_directories(coop_mjcf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coop_mjcf PUBLIC coop::core)
target_compile_options(coop_mjcf PRIVATE -Wall -Wextra -Wshadow -Werror)

add_executable(coop-mjcf main.cpp)
target_link_libraries(coop-mjcf PRIVATE coop_mjcf)
target_compile_options(coop-mjcf PRIVATE -Wall -Wextra -Werror)
install(TARGETS coop-mjcf RUNTIME DESTINATION bin)
