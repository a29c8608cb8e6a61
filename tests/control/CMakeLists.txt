# Task space, impedance law, closed loop on the model, and the KDL reference implementation of the tick
# (tests/control/reference, also the peer of tools/benchmarks/bench_control.cpp).
find_package(orocos_kdl REQUIRED)
coop_add_test(coop_test_control
  SOURCES test_task_space.cpp test_impedance.cpp test_closed_loop.cpp test_kdl_reference.cpp test_joint_limits.cpp
  LIBS ${orocos_kdl_LIBRARIES}
  TIMEOUT 2400)  # the closed-loop simulations take minutes in the Debug + sanitizer build
target_include_directories(coop_test_control PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
