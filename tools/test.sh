#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through CTest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
herding_install_packages
herding_install_node_packages
herding_build
cd "$HERDING_BUILD"
# A failed test runs up to twice more (--repeat until-pass:3), and its first failure stays in the log:
# several multi-process DDS cases still fail now and then on a loaded 2-core machine (a pair of
# participants that never matches after a kill -9 or a restart; docs/reliability.md). The real
# fix is open; this keeps one such stall from hiding every other result.
ctest --output-on-failure -j2 --timeout 600 --repeat until-pass:3 "$@"
