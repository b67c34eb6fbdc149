#!/bin/sh
# Installs the Debian packages Springbok builds and tests with.
# (libqhull-dev: the packaged MuJoCo CMake target names the libqhull_r headers.)
# As root: apt-get installs whatever is missing. Otherwise: prints the exact
# apt-get line and exits 1, so `make` stops before a build that cannot succeed.
#   sh scripts/install-deps.sh          what make build/test/demo need
#   sh scripts/install-deps.sh arm64    also the arm64 cross-build, its tests under
#                                       qemu and the package check (make firmware-arm64,
#                                       test-arm64, package, package-arm64)
set -eu

PACKAGES="
  build-essential cmake pkg-config
  libeigen3-dev
  libsundials-dev
  libyaml-cpp-dev
  libcli11-dev
  nlohmann-json3-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev libqhull-dev
  coinor-libipopt-dev
  libsocketcan-dev can-utils
  python3 python3-matplotlib python3-sympy
  parallel
"

# The leg computer (arm64) from Debian's multiarch archive. Eigen, CLI11 and
# nlohmann-json are header-only (Architecture: all): the amd64 installs serve both.
# libyaml-cpp-dev is Multi-Arch: no in Debian 12, so libyaml-cpp-dev:arm64 would
# remove the amd64 one: only its run-time library, libyaml-cpp0.7:arm64 (Multi-Arch:
# same), is installed; cmake/toolchains/aarch64-linux-gnu.cmake pairs it with the
# shared headers. libsocketcan-dev and libgtest-dev are Multi-Arch: same.
ARM64_PACKAGES="
  g++-aarch64-linux-gnu binutils-aarch64-linux-gnu
  qemu-user-static
  libyaml-cpp0.7:arm64 libsocketcan-dev:arm64 libgtest-dev:arm64
  lintian file
"
arm64=""
for arg in "$@"; do
  case "$arg" in
    arm64) arm64=1; PACKAGES="$PACKAGES $ARM64_PACKAGES" ;;
    *) echo "install-deps: unknown argument '$arg' (expected: arm64)" >&2; exit 2 ;;
  esac
done

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "install-deps: all Debian packages present"
  exit 0
fi

# arm64 packages need the architecture known to dpkg (and apt's arm64 lists).
add_arch=""
if [ -n "$arm64" ] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
  add_arch="dpkg --add-architecture arm64 && "
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing Debian packages; run as root:" >&2
  echo "  ${add_arch}apt-get update && apt-get install -y --no-install-recommends$missing" >&2
  exit 1
fi

echo "install-deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
if [ -n "$add_arch" ]; then
  dpkg --add-architecture arm64
fi
apt-get update -q
# shellcheck disable=SC2086
apt-get install -y -q --no-install-recommends $missing
