#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through CTest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
herding_install_packages
herding_install_node_packages
herding_build
cd "$HERDING_BUILD"
# Every test once: a test that fails now and then is a bug to find, not to try again.
ctest --output-on-failure -j2 --timeout 600 "$@"
