# What `cmake --install` puts where: the layout of the Debian package (cmake/Packaging.cmake),
# which installs under CPACK_PACKAGING_INSTALL_PREFIX=/usr. /etc/tnr and the systemd folder are
# Debian's fixed places, hence absolute. docs/deploy.md describes each file.
set(TNR_PACKAGING_DIR "${PROJECT_SOURCE_DIR}/packaging")
# Where this system's systemd wants units (systemd.pc): /lib/systemd/system on Debian 12, as its
# own packages have them (its lintian accepts /lib and /usr/lib alike: one folder on a merged
# /usr), /usr/lib/systemd/system from Debian 13.
pkg_get_variable(_tnr_unit_dir systemd systemdsystemunitdir)
if(NOT _tnr_unit_dir)
  set(_tnr_unit_dir /lib/systemd/system)
endif()
set(TNR_SYSTEMD_UNIT_DIR "${_tnr_unit_dir}" CACHE PATH "Where the package puts its systemd units")
# Folders CPack creates get 0755 whatever the umask (lintian: non-standard-dir-perm).
set(CMAKE_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
  OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

install(TARGETS tnr RUNTIME DESTINATION bin)

# The shipped configuration, every file the commands can ask for (tools/tnr/config_dir.hpp
# looks for them in /etc/tnr), and the services' sources. All conffiles (Packaging.cmake).
file(GLOB TNR_SHIPPED_CONFIG CONFIGURE_DEPENDS "${TNR_CONFIG_DIR}/*.yaml" "${TNR_CONFIG_DIR}/*.json")
file(GLOB TNR_SHIPPED_WORLDS CONFIGURE_DEPENDS "${TNR_CONFIG_DIR}/worlds/*.yaml")
install(FILES ${TNR_SHIPPED_CONFIG} "${TNR_PACKAGING_DIR}/tnr.env" DESTINATION "${TNR_SYSTEM_CONFIG_DIR}")
install(FILES ${TNR_SHIPPED_WORLDS} DESTINATION "${TNR_SYSTEM_CONFIG_DIR}/worlds")

install(FILES "${TNR_PACKAGING_DIR}/systemd/tnr-repeat@.service" "${TNR_PACKAGING_DIR}/systemd/tnr-teach.service"
  DESTINATION "${TNR_SYSTEMD_UNIT_DIR}")
install(FILES "${TNR_PACKAGING_DIR}/sysctl/60-tnr.conf" DESTINATION lib/sysctl.d)
install(FILES "${TNR_PACKAGING_DIR}/tmpfiles/tnr.conf" DESTINATION lib/tmpfiles.d)

# Debian wants the changelog and the man page compressed with gzip -9n (no name, no time stamp:
# the same bytes from every build). Made at build time, so an edit is picked up by `make`.
set(TNR_PACKAGE_STAGE "${PROJECT_BINARY_DIR}/packaging")
add_custom_command(OUTPUT "${TNR_PACKAGE_STAGE}/changelog.Debian.gz"
  COMMAND ${CMAKE_COMMAND} -E copy "${TNR_PACKAGING_DIR}/debian/changelog" "${TNR_PACKAGE_STAGE}/changelog.Debian"
  COMMAND gzip -9nf "${TNR_PACKAGE_STAGE}/changelog.Debian"
  DEPENDS "${TNR_PACKAGING_DIR}/debian/changelog" VERBATIM)
add_custom_command(OUTPUT "${TNR_PACKAGE_STAGE}/tnr.1.gz"
  COMMAND ${CMAKE_COMMAND} -E copy "${TNR_PACKAGING_DIR}/tnr.1" "${TNR_PACKAGE_STAGE}/tnr.1"
  COMMAND gzip -9nf "${TNR_PACKAGE_STAGE}/tnr.1"
  DEPENDS "${TNR_PACKAGING_DIR}/tnr.1" VERBATIM)
add_custom_target(tnr_package_files ALL DEPENDS "${TNR_PACKAGE_STAGE}/changelog.Debian.gz" "${TNR_PACKAGE_STAGE}/tnr.1.gz")

install(FILES "${TNR_PACKAGE_STAGE}/tnr.1.gz" DESTINATION share/man/man1)
install(FILES "${TNR_PACKAGING_DIR}/debian/lintian-overrides" DESTINATION share/lintian/overrides RENAME tnr)
install(FILES "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/docs/deploy.md"
  "${TNR_PACKAGING_DIR}/debian/copyright" "${TNR_PACKAGE_STAGE}/changelog.Debian.gz"
  DESTINATION share/doc/tnr)
