# Fieldbus HAL: CiA 402, CANopen over SocketCAN, EtherCAT-style process data (docs/fieldbus.md).
if(NOT TARGET coop_hal_cia402)
  return()
endif()
coop_add_test(coop_test_cia402 SOURCES test_cia402.cpp LIBS coop::hal_cia402)
