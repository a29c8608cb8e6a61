# POSIX host platform.
#  coop::platform        the console interface of platform/include/coop/platform/console.h (stdout, exit)
#  coop::platform_posix  real-time pacing of the control loop: absolute-deadline clock_nanosleep,
#                        SCHED_FIFO, mlockall and CPU affinity when permitted, late-cycle statistics
#                        (docs/simulation.md); whole-file reads and atomic, durable replacement (file_io.hpp);
#                        an owner-only, line-oriented control socket (control_socket.hpp)
add_library(coop_platform STATIC console_posix.cpp)
add_library(coop::platform ALIAS coop_platform)
target_include_directories(coop_platform PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/platform/include> $<INSTALL_INTERFACE:include>)
target_compile_options(coop_platform PRIVATE -Wall -Wextra -Werror)

find_package(Threads REQUIRED)
add_library(coop_platform_posix STATIC src/periodic_clock.cpp src/udp_socket.cpp src/file_io.cpp src/control_socket.cpp)
add_library(coop::platform_posix ALIAS coop_platform_posix)
target_include_directories(coop_platform_posix PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# The porting layer depends on nothing of coop: hal adapts it (hal/include/coop/hal/posix/).
target_link_libraries(coop_platform_posix PUBLIC coop::platform Threads::Threads)
target_compile_options(coop_platform_posix PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
