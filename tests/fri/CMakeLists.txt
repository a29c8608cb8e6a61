# FRI transport (docs/fri.md): codec, port and supervision against the emulated KRC, loopback end to end.
if(NOT TARGET coop_hal_fri)
  add_subdirectory(${PROJECT_SOURCE_DIR}/hal/fri ${PROJECT_BINARY_DIR}/hal/fri)
endif()
coop_add_test(coop_test_fri_codec SOURCES test_fri_codec.cpp LIBS coop::hal_fri)
if(TARGET coop_fri_krc)
  coop_add_test(coop_test_fri_port SOURCES test_fri_port.cpp LIBS coop_fri_krc)
endif()
if(TARGET coop_fri_krc)
  # real sockets on 127.0.0.1 (ephemeral ports), the KRC paced at 1 kHz on a thread: ~15 s
  coop_add_test(coop_test_fri_loopback SOURCES test_fri_loopback.cpp LIBS coop_fri_krc TIMEOUT 120)
endif()
