#!/usr/bin/env bash
# clang-tidy with .clang-tidy's checks over the project's own translation units (not the generated
# wire types), from a configured build's compile_commands.json. Exit 1 on a finding.
#   tools/tidy.sh [BUILD_DIR [FILE_REGEX]]   (default build/ and every file of common agents tools tests)
# Takes about 12 min on two cores; tools/lint.sh is the quick check (cppcheck, clang-format).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}
files=${2:-"^$root/(common|agents|tools|tests)/"}
command -v run-clang-tidy > /dev/null || { echo "tidy: no run-clang-tidy (apt-get install clang-tidy)"; exit 1; }
[ -f "$build/compile_commands.json" ] || { echo "tidy: no $build/compile_commands.json (configure and build first)"; exit 1; }
# The wire types' headers are generated at build time: build them before the tidy reads them.
cmake --build "$build" -j2 --target herding_idl > /dev/null
log=$(mktemp); trap 'rm -f "$log"' EXIT
# The database names no standard where gcc 12's default (C++17) is what the targets ask for;
# clang's default is C++14.
if ! run-clang-tidy -quiet -j 2 -p "$build" -extra-arg=-std=c++17 "$files" > "$log" 2>&1; then
  findings=$(sed 's/\x1b\[[0-9;]*m//g' "$log" | grep -E "(warning|error): " | sort -u)
  echo "$findings" | head -60
  echo "tidy: $(echo "$findings" | grep -c .) findings"
  exit 1
fi
echo "tidy: clean ($(grep -c '"file"' "$build/compile_commands.json") translation units in the database)"
