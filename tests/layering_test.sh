#!/bin/bash
# The layers of docs/architecture.md, checked on the includes: each folder may include only its
# own and lower ones, and the core (common/) no middleware or wire header at all.
#   common/math < common/scenario < common/herding < common/sim < common/io < common/protocol
#   < agents/dds < agents/nodes < agents/*_main.cpp, tools/
# usage: layering_test.sh SOURCE_DIR
set -u
cd "${1:?usage: layering_test.sh SOURCE_DIR}" || exit 2
layers=(common/math common/scenario common/herding common/sim common/io common/protocol agents/dds agents/nodes)
rank() {  # the layer of a path; the mains and tools are above every layer
  local i
  for i in "${!layers[@]}"; do
    case "$1" in "${layers[$i]}"/*) echo "$i"; return ;; esac
  done
  echo "${#layers[@]}"
}
failures=0
while IFS=: read -r file line include; do
  target=${include#*\"}
  target=${target%\"*}
  case "$target" in common/* | agents/*) ;; *) continue ;; esac
  if (( $(rank "$target") > $(rank "$file") )); then
    echo "FAIL: $file:$line includes $target, a layer above it"
    failures=$((failures + 1))
  fi
done < <(grep -rn '^#include "' common agents tools --include=*.h --include=*.cpp)
# The core: no DDS, no generated wire type.
if grep -rnE '^#include [<"](fastdds|fastrtps|herding\.h|herdingPubSubTypes)' common; then
  echo "FAIL: the core includes a middleware or wire header (above)"
  failures=$((failures + 1))
fi
# The logger's pure parts: no DDS, no wire type, no adapter (tools/logger/CMakeLists.txt).
pure_logger=(tools/logger/mcap tools/logger/scene tools/logger/foxglove tools/logger/recording/run_export.h
             tools/logger/recording/run_export.cpp)
if grep -rnE '^#include [<"](fastdds|fastrtps|herding\.h|herdingPubSubTypes|agents/|tools/logger/wire/)' "${pure_logger[@]}"; then
  echo "FAIL: a pure part of the logger includes a middleware, wire or adapter header (above)"
  failures=$((failures + 1))
fi
if (( failures > 0 )); then exit 1; fi
echo "PASS: $(grep -rln '^#include "' common agents tools --include=*.h --include=*.cpp | wc -l) files keep the layers"
