coop_add_test(coop_test_math SOURCES test_quaternion.cpp test_linalg.cpp test_rbf.cpp test_status.cpp)
