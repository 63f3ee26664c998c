# The deployment: where tnr finds its configuration, the systemd units, and the Debian package
# CPack makes of this build tree, unpacked and run, checked by dpkg-deb and lintian
# (docs/deploy.md).
tnr_add_test(test_package
  package_support.cpp
  test_config_lookup.cpp
  test_units.cpp
  test_deb.cpp)
target_link_libraries(test_package PRIVATE tnr_config_dir)
target_compile_definitions(test_package PRIVATE
  TNR_BUILD_DIR="${PROJECT_BINARY_DIR}"
  TNR_PACKAGING_DIR="${TNR_PACKAGING_DIR}"
  TNR_CPACK_COMMAND="${CMAKE_CPACK_COMMAND}"
  TNR_SYSTEM_CONFIG_DIR="${TNR_SYSTEM_CONFIG_DIR}"
  TNR_SYSTEMD_UNIT_DIR="${TNR_SYSTEMD_UNIT_DIR}"
  TNR_DEB_VERSION="${PROJECT_VERSION}-${TNR_DEBIAN_REVISION}")
# The package is made from the built tree: the compressed changelog and man page too.
add_dependencies(test_package tnr_package_files)
