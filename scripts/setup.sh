#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine for UniDiffGrasp: the Debian packages the
# C++ runtime builds against, a Python virtual environment (.venv) with the
# unidiffgrasp package, and a Release build in build/. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBS=(build-essential cmake ninja-build pkg-config
      libeigen3-dev libfcl-dev libpcl-dev libopencv-dev libbullet-dev libbullet-extras-dev
      liburdfdom-dev liborocos-kdl-dev libnlopt-cxx-dev libgtest-dev nlohmann-json3-dev
      libcli11-dev libqhull-dev libpng-dev)

missing=()
for p in "${DEBS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
fi
if ! .venv/bin/python -c "import unidiffgrasp" 2>/dev/null || [ python/pyproject.toml -nt .venv/.installed ]; then
  echo "setup: installing the Python package (torch==2.13.0, CPU) into .venv"
  .venv/bin/pip install -q --disable-pip-version-check -e 'python[dev]'
  touch .venv/.installed
fi

BUILD_DIR=${BUILD_DIR:-build}
echo "setup: building in $BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
echo "setup: done"
