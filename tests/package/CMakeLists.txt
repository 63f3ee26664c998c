# The deployment (docs/deploy.md): where tnr finds its configuration and the systemd units
# (test_deploy), and the Debian package CPack makes of this build tree, read by dpkg-deb,
# unpacked and run, and linted (test_package).
set(TNR_PACKAGE_TEST_DEFINITIONS
  TNR_BUILD_DIR="${PROJECT_BINARY_DIR}"
  TNR_PACKAGING_DIR="${TNR_PACKAGING_DIR}"
  TNR_CPACK_COMMAND="${CMAKE_CPACK_COMMAND}"
  TNR_SYSTEM_CONFIG_DIR="${TNR_SYSTEM_CONFIG_DIR}"
  TNR_SYSTEMD_UNIT_DIR="${TNR_SYSTEMD_UNIT_DIR}"
  TNR_DEB_VERSION="${PROJECT_VERSION}-${TNR_DEBIAN_REVISION}"
  TNR_PACKAGE_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

tnr_add_test(test_deploy package_support.cpp test_config_lookup.cpp test_units.cpp)
target_link_libraries(test_deploy PRIVATE tnr_config_dir)
target_compile_definitions(test_deploy PRIVATE ${TNR_PACKAGE_TEST_DEFINITIONS})

# One package per ctest run: Package.Build packs the built tree (cpack runs the `preinstall`
# target first, a make that finds everything built: ~10 s in all) into deb/, and every
# Package.* test reads that one. Run by hand, test_package packs its own into a temporary folder.
set(TNR_TEST_DEB_DIR "${CMAKE_CURRENT_BINARY_DIR}/deb")
add_test(NAME Package.Build COMMAND ${CMAKE_COMMAND} -DCPACK=${CMAKE_CPACK_COMMAND}
  -DCONFIG=${PROJECT_BINARY_DIR}/CPackConfig.cmake -DOUT=${TNR_TEST_DEB_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_deb.cmake)
set_tests_properties(Package.Build PROPERTIES FIXTURES_SETUP tnr_deb TIMEOUT 300)
tnr_add_test(test_package package_support.cpp test_deb.cpp
  PROPERTIES FIXTURES_REQUIRED tnr_deb ENVIRONMENT "TNR_TEST_DEB_DIR=${TNR_TEST_DEB_DIR}")
target_compile_definitions(test_package PRIVATE ${TNR_PACKAGE_TEST_DEFINITIONS})
# The package is made from the built tree: the compressed changelog and man page too.
add_dependencies(test_package tnr_package_files)
