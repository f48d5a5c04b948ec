# Man pages (help2man, from each executable's --help and --version plus docs/man/*.h2m) and the
# Debian package (CPack DEB). scripts/package.sh configures a build for this; see docs/packaging.md.

# --- Man pages ---------------------------------------------------------------------------------
# Generated at build time from the executables themselves, so they cannot drift from --help.
# A cross build runs the executables under CMAKE_CROSSCOMPILING_EMULATOR (qemu-user).
find_program(LICD_HELP2MAN help2man)
find_program(LICD_GZIP gzip)
option(LICD_BUILD_MANPAGES "Generate the man pages with help2man" ON)
set(licd_man_programs
  "licd|LiDAR-inertial-camera odometry daemon"
  "lic-inspect|decode VLP-16 and Xsens captures to text"
  "lic-sim|wire-level VLP-16, Xsens MTi and camera simulator with ground truth"
  "lic-replay|run the licd estimator over a recording"
  "lic-eval|accuracy and consistency of licd trajectories"
  "lic-observability|observability of the LiDAR-IMU system with planes"
  "lic-subscribe|receive, check and print a licd pose stream")
if(LICD_BUILD_MANPAGES AND LICD_HELP2MAN AND LICD_GZIP)
  set(licd_man_dir ${CMAKE_BINARY_DIR}/man)
  set(licd_man_pages "")
  foreach(entry IN LISTS licd_man_programs)
    string(REPLACE "|" ";" entry "${entry}")
    list(GET entry 0 program)
    list(GET entry 1 summary)
    if(NOT TARGET ${program})
      continue()
    endif()
    # help2man names the page after the first word of --version; a wrapper lets it run a
    # cross-built executable through the emulator.
    set(runner $<TARGET_FILE:${program}>)
    if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
      list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
      file(GENERATE OUTPUT ${licd_man_dir}/bin/${program}
           CONTENT "#!/bin/sh\nexec ${emulator} $<TARGET_FILE:${program}> \"$@\"\n"
           FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
      set(runner ${licd_man_dir}/bin/${program})
    endif()
    set(include_file ${PROJECT_SOURCE_DIR}/docs/man/${program}.h2m)
    set(page ${licd_man_dir}/${program}.1)
    add_custom_command(OUTPUT ${page}.gz
      COMMAND ${LICD_HELP2MAN} --no-info --section=1 --name=${summary} --include=${include_file}
              --output=${page} ${runner}
      COMMAND ${LICD_GZIP} -9nf ${page}
      DEPENDS ${program} ${include_file}
      COMMENT "Man page ${program}.1 (help2man)"
      VERBATIM)
    list(APPEND licd_man_pages ${page}.gz)
  endforeach()
  add_custom_target(licd_manpages ALL DEPENDS ${licd_man_pages})
  install(FILES ${licd_man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
elseif(LICD_BUILD_MANPAGES)
  message(STATUS "help2man or gzip not found: no man pages (scripts/install-deps.sh installs help2man)")
endif()

# --- Debian package ------------------------------------------------------------------------------
# Files only the package needs: the changelog and copyright lintian requires, the maintainer
# scripts (system user, configuration check, systemd), the sysusers.d entry.
# The project's own identity (its commits'); a distributor sets theirs.
set(LICD_PACKAGE_MAINTAINER "Licd maintainers <maintainers@users.noreply.licd.example>"
    CACHE STRING "Maintainer: field of the Debian package")
set(CPACK_PACKAGE_CONTACT "${LICD_PACKAGE_MAINTAINER}")
set(licd_pkg ${PROJECT_SOURCE_DIR}/packaging/debian)
set(licd_pkg_build ${CMAKE_BINARY_DIR}/packaging)
string(TIMESTAMP licd_changelog_date "%a, %d %b %Y %H:%M:%S +0000" UTC)  # honours SOURCE_DATE_EPOCH
configure_file(${licd_pkg}/changelog.in ${licd_pkg_build}/changelog @ONLY)
add_custom_command(OUTPUT ${licd_pkg_build}/changelog.gz
  COMMAND ${CMAKE_COMMAND} -E copy ${licd_pkg_build}/changelog ${licd_pkg_build}/changelog.tmp
  COMMAND gzip -9nf ${licd_pkg_build}/changelog.tmp
  COMMAND ${CMAKE_COMMAND} -E rename ${licd_pkg_build}/changelog.tmp.gz ${licd_pkg_build}/changelog.gz
  DEPENDS ${licd_pkg_build}/changelog VERBATIM)
add_custom_target(licd_changelog ALL DEPENDS ${licd_pkg_build}/changelog.gz)
install(FILES ${licd_pkg_build}/changelog.gz ${licd_pkg}/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The operator's documents next to pose-protocol.md (daemon/CMakeLists.txt).
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/licd.md ${PROJECT_SOURCE_DIR}/docs/daemon-outputs.md
              ${PROJECT_SOURCE_DIR}/docs/recording-format.md ${PROJECT_SOURCE_DIR}/docs/time-model.md
              ${PROJECT_SOURCE_DIR}/docs/architecture.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${licd_pkg}/licd.sysusers DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d RENAME licd.conf)
foreach(script postinst prerm postrm)
  configure_file(${licd_pkg}/${script}.in ${licd_pkg_build}/control/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()
file(WRITE ${licd_pkg_build}/control/conffiles "${CMAKE_INSTALL_FULL_SYSCONFDIR}/licd/licd.yaml\n")

if(NOT LICD_DEB_ARCH)
  execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE LICD_DEB_ARCH
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME licd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "LiDAR-inertial-camera odometry daemon")
set(CPACK_PACKAGE_DESCRIPTION "licd estimates the 6-DoF pose of a vehicle or robot in real time from a
Velodyne VLP-16, an Xsens MTi IMU and a global-shutter camera (LIC-Fusion 2.0:
a sliding-window MSCKF with camera and LiDAR clones and online calibration).
It runs as a hardened systemd service and streams poses over UDP, MAVLink and
CAN. The package also holds the tools: lic-inspect, lic-sim, lic-replay,
lic-eval, lic-observability and lic-subscribe.")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${LICD_DEB_ARCH})
set(CPACK_DEBIAN_FILE_NAME "licd_${PROJECT_VERSION}_${LICD_DEB_ARCH}.deb")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # Depends: from the shared libraries actually linked
if(CMAKE_CROSSCOMPILING AND LICD_ARM64_SYSROOT)
  # The target's libraries are in the sysroot, not in dpkg's database: dpkg-shlibdeps finds them
  # there (-l) and takes their packages from the sysroot's shlibs lines (debian/shlibs.local,
  # written by a pre-build script into CPack's staging directory, which CPack removes after).
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS
      ${LICD_ARM64_SYSROOT}/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} ${LICD_ARM64_SYSROOT}/usr/lib)
  file(WRITE ${licd_pkg_build}/shlibs_local.cmake
       "file(MAKE_DIRECTORY \${CPACK_TEMPORARY_DIRECTORY}/debian)\n"
       "file(COPY_FILE ${LICD_ARM64_SYSROOT}/.licd-shlibs \${CPACK_TEMPORARY_DIRECTORY}/debian/shlibs.local)\n")
  set(CPACK_PRE_BUILD_SCRIPTS ${licd_pkg_build}/shlibs_local.cmake)
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3")  # plot_eval.py
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${licd_pkg_build}/control/conffiles ${licd_pkg_build}/control/postinst
    ${licd_pkg_build}/control/prerm ${licd_pkg_build}/control/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
set(CPACK_STRIP_FILES ON)
set(CPACK_OUTPUT_FILE_PREFIX ${CMAKE_BINARY_DIR}/deb)
include(CPack)
