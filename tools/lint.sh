#!/usr/bin/env bash
# Static checks of the project's own C++ (not the generated wire types): cppcheck's warning,
# performance and portability checks, and clang-format against .clang-format. Exit 1 on a finding.
#   tools/lint.sh [SOURCE_DIR]
set -uo pipefail
cd "${1:-$(dirname "${BASH_SOURCE[0]}")/..}" || exit 2
status=0
mapfile -t sources < <(git ls-files '*.cpp' '*.h' 2>/dev/null || find common agents tools tests -name '*.cpp' -o -name '*.h')
if command -v cppcheck > /dev/null; then
  cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability --std=c++17 --inline-suppr -I . --library=googletest \
    --suppress=missingIncludeSystem common agents tools tests || status=1
else
  echo "lint: no cppcheck (apt-get install cppcheck)"; status=1
fi
if command -v clang-format > /dev/null; then
  if ! findings=$(clang-format --dry-run --Werror "${sources[@]}" 2>&1); then
    echo "$findings" | grep -E "error:" | head -20
    status=1
  fi
else
  echo "lint: no clang-format (apt-get install clang-format)"; status=1
fi
[ $status -eq 0 ] && echo "lint: cppcheck and clang-format clean (${#sources[@]} files)"
exit $status
