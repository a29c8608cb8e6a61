coop_add_test(coop_test_controller SOURCES test_controller.cpp test_skill_store.cpp TIMEOUT 1800)
