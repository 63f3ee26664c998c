# The Debian package, by CPack's DEB generator (no debhelper): `cmake --build build --target
# package` (or scripts/package.sh) makes build/tnr_<version>-<revision>_<arch>.deb from the
# rules in cmake/Install.cmake. What debhelper would do by itself is spelt out here: the
# conffiles list, the maintainer scripts, the shared-library dependencies.

# The version is the project's; the Debian revision is the top entry's of
# packaging/debian/changelog, so the changelog shipped and the package's version agree.
file(STRINGS "${TNR_PACKAGING_DIR}/debian/changelog" _tnr_changelog_top LIMIT_COUNT 1)
if(NOT _tnr_changelog_top MATCHES "^tnr \\(([^)-]+)-([^)]+)\\) ")
  message(FATAL_ERROR "packaging/debian/changelog: the first line is not `tnr (VERSION-REVISION) ...`")
endif()
set(TNR_DEBIAN_REVISION "${CMAKE_MATCH_2}")
if(NOT CMAKE_MATCH_1 STREQUAL PROJECT_VERSION)
  message(WARNING "packaging/debian/changelog's top entry is ${CMAKE_MATCH_1}, the project is ${PROJECT_VERSION}: "
    "add a changelog entry, or the package carries a stale changelog")
endif()

set(TNR_PACKAGE_MAINTAINER "tnr maintainers <maintainers@users.noreply.tnr.example>"
  CACHE STRING "The package's Maintainer field")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME tnr)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "tnr developers")
set(CPACK_PACKAGE_CONTACT "${TNR_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "LiDAR teach and repeat for a Clearpath Husky with a Velodyne HDL-32E")
set(CPACK_PACKAGE_DESCRIPTION [=[An operator drives a route once (teach); an offline tool prunes the dense
map to the nodes that are really needed; then the robot drives the route by
itself (repeat), localising by ICP against the stored local maps.

This package holds the tnr program, its configuration in /etc/tnr, the
systemd units tnr-repeat@.service (drive a taught route) and tnr-teach.service
(teach one live), and the socket buffer limit the lidar needs.]=])
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # lintian: unstripped-binary-or-object

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # tnr_<version>-<revision>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE "${TNR_DEBIAN_REVISION}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${TNR_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Depends: what dpkg-shlibdeps finds for the libraries tnr links (dpkg-dev), and adduser for
# the postinst.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS adduser)

# Everything under /etc is a conffile: dpkg keeps an operator's edits over an upgrade (and asks
# when the shipped file changed too). The list is made from the same globs Install.cmake uses.
set(_tnr_conffiles "${TNR_SYSTEM_CONFIG_DIR}/tnr.env")
foreach(_f IN LISTS TNR_SHIPPED_CONFIG)
  get_filename_component(_name "${_f}" NAME)
  string(APPEND _tnr_conffiles "\n${TNR_SYSTEM_CONFIG_DIR}/${_name}")
endforeach()
foreach(_f IN LISTS TNR_SHIPPED_WORLDS)
  get_filename_component(_name "${_f}" NAME)
  string(APPEND _tnr_conffiles "\n${TNR_SYSTEM_CONFIG_DIR}/worlds/${_name}")
endforeach()
file(CONFIGURE OUTPUT "${TNR_PACKAGE_STAGE}/conffiles" CONTENT "${_tnr_conffiles}\n" @ONLY)

set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${TNR_PACKAGE_STAGE}/conffiles"
  "${TNR_PACKAGING_DIR}/debian/postinst" "${TNR_PACKAGING_DIR}/debian/prerm" "${TNR_PACKAGING_DIR}/debian/postrm")
# Control files get 0644 and the scripts 0755, whatever their modes in the checkout.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

# `package_source` would otherwise tar the build folders and .git too.
set(CPACK_SOURCE_IGNORE_FILES "/[.]git/" "/build[^/]*/")

include(CPack)
