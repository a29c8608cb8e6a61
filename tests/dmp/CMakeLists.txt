coop_add_test(coop_test_dmp SOURCES test_dmp.cpp test_encoder.cpp)
