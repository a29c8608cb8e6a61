# What a program on the real robots runs on, below the control law: whole-file I/O and the skill file
# (platform/posix, hal/posix), the lock-free ring from the control thread to a writer (hal), the real-time
# setup's report and the owner-only control socket (platform/posix), the 1 kHz loop on its thread (hal/posix,
# in real time on the model plant).
if(TARGET coop_hal_posix)
  coop_add_test(coop_test_runtime
    SOURCES test_file_io.cpp test_skill_file.cpp test_spsc_ring.cpp test_real_time.cpp test_real_time_loop.cpp
            test_control_socket.cpp
    LIBS coop::hal_posix coop::hal_sim)
endif()
