# cpack -G DEB (in the build folder): two Debian packages from the install components of cmake/install.cmake.
#   tava      runtime: /usr/bin/tava, /usr/share/tava/web (pages + vendor files), /usr/lib/systemd/system/
#             tava.service, /usr/share/tava/deploy (the nginx site, the default study), /usr/share/tava/examples;
#             its maintainer scripts (packaging/debian) make the user tava, /etc/tava (root:tava 750),
#             /var/lib/tava, /var/backups/tava and /var/log/tava (tava:tava 750).
#   tava-dev  development: the static libraries, their headers, the CMake package and tava.pc.
# The shared-library dependencies are computed by dpkg-shlibdeps (Debian's dpkg-dev).
if(NOT TAVA_SERVER)
  return()
endif()

set(CPACK_PACKAGE_NAME tava)
set(CPACK_PACKAGE_VENDOR "tava")
set(CPACK_PACKAGE_CONTACT "tava maintainers <tava@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "trust-aware value alignment: experiment server, simulator and statistics")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME tava)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "nginx, postgresql-client")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "certbot, python3-certbot-nginx")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/debian/postinst ${PROJECT_SOURCE_DIR}/packaging/debian/prerm
    ${PROJECT_SOURCE_DIR}/packaging/debian/postrm)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME tava-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "libboost-dev (>= 1.74), libnlopt-cxx-dev, nlohmann-json3-dev (>= 3.11), libtomlplusplus-dev, pkg-config")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "tava: the experiment server (tava serve), simulator and report")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION "tava: the C++ libraries (CMake package tava, pkg-config tava)")
include(CPack)
