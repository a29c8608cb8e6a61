# coop-mjcf: MJCF of the arm(s) from the core's parameters (the writer is coop::hal_mjcf, hal/sim).
add_executable(coop-mjcf main.cpp)
target_link_libraries(coop-mjcf PRIVATE coop::hal_mjcf)
target_compile_options(coop-mjcf PRIVATE -Wall -Wextra -Werror)
install(TARGETS coop-mjcf RUNTIME DESTINATION bin)
