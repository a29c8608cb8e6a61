# cmake --install + find_package(coop) + pkg-config: install this build into a temporary prefix and build
# the consumer projects against it (install_check.cmake says what it checks).
include(GNUInstallDirs)
add_test(NAME coop_install_find_package
  COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-check
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DGENERATOR=${CMAKE_GENERATOR}
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DVERSION=${PROJECT_VERSION}
          -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
          -DDOCDIR=${CMAKE_INSTALL_DOCDIR}
          -DCXX=${CMAKE_CXX_COMPILER}
          -DPKG_CONFIG=${PKG_CONFIG_EXECUTABLE}
          -DSANITIZE=${COOP_SANITIZERS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(coop_install_find_package PROPERTIES TIMEOUT 300 LABELS install)
