#!/usr/bin/env bash
# Builds and installs ARGoS3 (the simulator only: no Qt, no documentation) from its source tree.
#   bash integrations/argos3/build_argos3.sh SRC PREFIX
# SRC: a checkout of https://github.com/ilpincy/argos3 (checked at commit 421bd76, 3.0.0-beta59; the
# version flags below name that release, for a tree without git history).
# Needs cmake, g++, pkg-config and the FreeImage and Lua 5.3 headers (installed with apt-get when
# missing and run as root). About 6.5 minutes on 2 cores. Afterwards `baldwin argos ... --argos PREFIX`
# (or ARGOS3_PREFIX=PREFIX) finds it; docs/argos.md.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 ARGOS3_SOURCE_TREE INSTALL_PREFIX" >&2; exit 2; }
SRC=$(readlink -f "$1"); PREFIX=$(readlink -m "$2")
[ -f "$SRC/src/CMakeLists.txt" ] || { echo "$SRC is not an ARGoS3 source tree (no src/CMakeLists.txt)" >&2; exit 2; }
missing=()
for tool in cmake g++ pkg-config; do command -v "$tool" >/dev/null || missing+=("$tool"); done
for pkg in libfreeimage-dev libfreeimageplus-dev liblua5.3-dev; do dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg"); done
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" = 0 ] || { echo "install first: apt-get install ${missing[*]}" >&2; exit 2; }
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
BUILD=$(mktemp -d); trap 'rm -rf "$BUILD"' EXIT
cmake -S "$SRC/src" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$PREFIX" \
  -DARGOS_BUILD_FOR=simulator -DARGOS_DOCUMENTATION=OFF -DARGOS_FORCE_NO_QTOPENGL=ON \
  -DARGOS_INSTALL_LDSOCONF=OFF -DARGOS_BUILD_NATIVE=OFF \
  -DCPACK_PACKAGE_VERSION_MAJOR=3 -DCPACK_PACKAGE_VERSION_MINOR=0 -DCPACK_PACKAGE_VERSION_PATCH=0 \
  -DCPACK_PACKAGE_RELEASE=beta59 >"$BUILD/cmake.log" 2>&1 \
  || { tail -20 "$BUILD/cmake.log" >&2; exit 1; }
cmake --build "$BUILD" --parallel "$(nproc)" >"$BUILD/make.log" 2>&1 || { grep -m5 -i error "$BUILD/make.log" >&2; exit 1; }
cmake --install "$BUILD" >"$BUILD/install.log" 2>&1 || { tail -5 "$BUILD/install.log" >&2; exit 1; }
echo "ARGoS3 installed in $PREFIX"
