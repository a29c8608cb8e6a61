# FRI transport (docs/fri.md): codec, port and supervision against the emulated KRC, loopback end to end.
coop_add_test(coop_test_fri_codec SOURCES test_fri_codec.cpp LIBS coop::hal_fri)
if(TARGET coop_fri_krc)
  # lock-step against the emulated KRC (simulated time; slow only in the sanitizer build)
  coop_add_test(coop_test_fri_port SOURCES test_fri_port.cpp LIBS coop_fri_krc TIMEOUT 900)
  coop_add_test(coop_test_fri_loss SOURCES test_fri_loss.cpp LIBS coop_fri_krc TIMEOUT 900)
  # Real sockets on 127.0.0.1 (ephemeral ports), stepped on simulated time: deterministic in every build.
  # The Debug (sanitizer) build runs the short form only (the whole scenario takes over 3 min there).
  coop_add_test(coop_test_fri_loopback SOURCES test_fri_loopback.cpp LIBS coop_fri_krc TIMEOUT 900)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_definitions(coop_test_fri_loopback PRIVATE COOP_FRI_LOOPBACK_SHORT)
  endif()
endif()
