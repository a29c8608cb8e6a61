# cmake --install: headers, the core library and a CMake package so users can find_package(coop).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/coop DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS coop_core EXPORT coopTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT coopTargets NAMESPACE coop:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coop)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/coopConfig.cmake.in
  ${PROJECT_BINARY_DIR}/coopConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coop)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/coopConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/coopConfig.cmake ${PROJECT_BINARY_DIR}/coopConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coop)
