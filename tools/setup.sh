#!/usr/bin/env bash
# Installs the Debian packages the project needs (only those missing) and builds into build/.
# Sourced by tools/demo.sh and tools/test.sh; safe to run again: it skips what is done.
set -euo pipefail

HERDING_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HERDING_BUILD="${HERDING_BUILD:-$HERDING_ROOT/build}"

HERDING_PACKAGES=(
  cmake g++ make pkg-config ccache
  libeigen3-dev libyaml-cpp-dev libgtest-dev libcli11-dev nlohmann-json3-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  python3-matplotlib python3-numpy python3-yaml python3-pil
  libssl-dev openssl tcpdump
  iproute2 iptables psmisc
  libboost-dev chromium
  cppcheck clang-format clang-tidy
)

herding_install_packages() {
  local missing=()
  for p in "${HERDING_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all Debian packages present"
    return
  fi
  echo "setup: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# The npm packages of the tests (no lock file is kept): the independent MCAP reader of the logger
# tests with the scene's schema check (@foxglove/schemas, ajv), and the Foxglove WebSocket client,
# CDR decoder and Chromium driver of the serve tests.
herding_install_node_packages() {
  local dirs=()
  local reader="$HERDING_ROOT/tests/mcap_reader/node_modules"
  [ -d "$reader/@mcap/core" ] && [ -d "$reader/@foxglove/schemas" ] && [ -d "$reader/ajv" ] || dirs+=("$HERDING_ROOT/tests/mcap_reader")
  [ -d "$HERDING_ROOT/tests/serve_client/node_modules/playwright-core" ] || dirs+=("$HERDING_ROOT/tests/serve_client")
  if [ ${#dirs[@]} -eq 0 ]; then
    echo "setup: npm packages present"
    return
  fi
  if ! command -v npm > /dev/null; then
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
  fi
  local dir
  for dir in "${dirs[@]}"; do
    (cd "$dir" && npm install --no-audit --no-fund --no-package-lock --loglevel=error)
  done
}

herding_build() {
  # Paths below the source root are hashed relative to it: every clone shares one compiler cache.
  export CCACHE_BASEDIR="$HERDING_ROOT" CCACHE_NOHASHDIR=1
  if [ ! -f "$HERDING_BUILD/CMakeCache.txt" ]; then
    cmake -S "$HERDING_ROOT" -B "$HERDING_BUILD" -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build "$HERDING_BUILD" -j2
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  herding_install_packages
  herding_build
fi
