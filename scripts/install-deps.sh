#!/bin/sh
# Installs the Debian packages Springbok builds and tests with.
# (libqhull-dev: the packaged MuJoCo CMake target names the libqhull_r headers.)
# As root: apt-get installs whatever is missing. Otherwise: prints the exact
# apt-get line and exits 1, so `make` stops before a build that cannot succeed.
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
  python3 python3-matplotlib
"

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

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing Debian packages; run as root:" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends$missing" >&2
  exit 1
fi

echo "install-deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
# shellcheck disable=SC2086
apt-get install -y -q --no-install-recommends $missing
