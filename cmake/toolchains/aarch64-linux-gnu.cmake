# Cross-build for the leg computer (arm64) on a Debian amd64 machine, against Debian's
# multiarch arm64 libraries (scripts/install-deps.sh: dpkg --add-architecture arm64,
# g++-aarch64-linux-gnu, qemu-user-static, lib*:arm64). There is no sysroot: arm64
# libraries live in /usr/lib/aarch64-linux-gnu, headers are shared under /usr/include.
#   cmake -S . -B build/arm64 --toolchain cmake/toolchains/aarch64-linux-gnu.cmake -DSPRINGBOK_FIRMWARE_ONLY=ON
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(SPRINGBOK_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${SPRINGBOK_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${SPRINGBOK_TRIPLET}-g++)
# Debian's multiarch directory: find_library/find_package look in /usr/lib/<triplet>.
set(CMAKE_LIBRARY_ARCHITECTURE ${SPRINGBOK_TRIPLET})

# Test executables (and gtest discovery) run through qemu's user-mode emulator, with
# the multiarch loader /lib/ld-linux-aarch64.so.1 of libc6:arm64 (installed with the
# arm64 libraries). Not `-L /usr/aarch64-linux-gnu`: that loader is libc6-arm64-cross's
# (2.36-8cross1) while the host's ld.so.cache hands it libc6:arm64's libc.so.6
# (2.36-9+deb12u*); the mixed pair hangs in the first pthread_create. Without libc6:arm64
# (no multiarch libraries) -L is the only loader there is, and consistent.
find_program(SPRINGBOK_QEMU_AARCH64 qemu-aarch64-static)
if(SPRINGBOK_QEMU_AARCH64 AND EXISTS /lib/ld-linux-aarch64.so.1)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${SPRINGBOK_QEMU_AARCH64})
elseif(SPRINGBOK_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${SPRINGBOK_QEMU_AARCH64} -L /usr/${SPRINGBOK_TRIPLET})
endif()

# Programs are host programs (python, pkg-config); libraries, headers and CMake
# packages are the target's. /usr stays the root: multiarch keeps them apart.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# pkg-config (libsocketcan) must read the arm64 .pc files, not the amd64 ones.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${SPRINGBOK_TRIPLET}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# Debian 12's libyaml-cpp-dev is Multi-Arch: no, so libyaml-cpp-dev:arm64 would remove
# the amd64 one every other build needs. The install script installs only the arm64
# run-time library (libyaml-cpp0.7:arm64, Multi-Arch: same); the headers are
# architecture-independent and come from the amd64 -dev package. This package config
# joins the two (unless a real arm64 config is present, e.g. on a later Debian).
if(NOT EXISTS /usr/lib/${SPRINGBOK_TRIPLET}/cmake/yaml-cpp/yaml-cpp-config.cmake)
  set(yaml-cpp_DIR ${CMAKE_CURRENT_LIST_DIR}/multiarch-yaml-cpp CACHE PATH
      "yaml-cpp for the cross-build: arm64 run-time library + shared headers")
endif()
