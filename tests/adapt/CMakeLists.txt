coop_add_test(coop_test_adapt SOURCES test_stiffness.cpp test_speed.cpp test_lead_bound.cpp test_repetition.cpp test_crc32.cpp)
