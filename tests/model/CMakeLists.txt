# Model suites: finite differences and identities (no peers), and the peers Orocos KDL and MuJoCo
# (test-only dependencies; the MuJoCo model comes from the tools/mjcf generator, not from a second copy
# of the numbers).
find_package(orocos_kdl REQUIRED)
find_package(mujoco REQUIRED)

coop_add_test(coop_test_model
  SOURCES test_model_properties.cpp test_model_kdl.cpp test_model_mujoco.cpp
  LIBS coop::hal_mjcf mujoco::mujoco ${orocos_kdl_LIBRARIES})
target_include_directories(coop_test_model PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
