# Cross build for Debian arm64 (aarch64) with crossbuild-essential-arm64:
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm64.cmake
#   scripts/package.sh --arch arm64
# The target's libraries come from one of:
#   * :arm64 multiarch packages installed on this machine (dpkg --add-architecture arm64) —
#     on Debian 12 not co-installable with the amd64 OpenCV and yaml-cpp -dev packages
#     (docs/performance.md, "arm64"), so only on a machine that builds for arm64 alone;
#   * an extracted arm64 Debian tree named by LICD_ARM64_SYSROOT (environment or -D).
# Executables (tests, help2man for the man pages) run under qemu-user (qemu-user-static).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(LICD_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${LICD_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${LICD_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${LICD_CROSS_TRIPLE})
set(LICD_DEB_ARCH arm64 CACHE STRING "Debian architecture of the package")

if(NOT LICD_ARM64_SYSROOT AND DEFINED ENV{LICD_ARM64_SYSROOT})
  set(LICD_ARM64_SYSROOT $ENV{LICD_ARM64_SYSROOT})
endif()
# try_compile projects read this file again: hand them the sysroot (they share the environment,
# so a run without it would reset PKG_CONFIG_LIBDIR for the main project).
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES LICD_ARM64_SYSROOT)
if(LICD_ARM64_SYSROOT)
  set(CMAKE_SYSROOT ${LICD_ARM64_SYSROOT})
  set(licd_pc_root ${LICD_ARM64_SYSROOT})
  set(ENV{PKG_CONFIG_SYSROOT_DIR} ${LICD_ARM64_SYSROOT})
  set(licd_qemu_prefix ${LICD_ARM64_SYSROOT})
else()
  set(licd_pc_root "")
  set(licd_qemu_prefix /usr/${LICD_CROSS_TRIPLE})
endif()
# pkg-config (libpcap, libsystemd) must read the target's .pc files, never the host's.
set(ENV{PKG_CONFIG_LIBDIR}
    "${licd_pc_root}/usr/lib/${LICD_CROSS_TRIPLE}/pkgconfig:${licd_pc_root}/usr/share/pkgconfig")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

find_program(LICD_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
if(LICD_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${LICD_QEMU_AARCH64} -L ${licd_qemu_prefix})
endif()
