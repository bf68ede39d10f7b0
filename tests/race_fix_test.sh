#!/usr/bin/env bash
# Fast DDS 2.9.0-2.9.1's SecurityManager race fix (agents/dds/fastdds_race_fix.cpp): every executable
# given as an argument exports both wrappers, and the library binds its own calls to them.
# Usage: race_fix_test.sh EXECUTABLE...  (registered only when the fix is built)
set -u
symbols=(
  _ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE
  _ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE
)
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
for exe in "$@"; do
  name=$(basename "$exe")
  exported=$(nm -D --defined-only "$exe")
  # --help loads the library without making a participant; BIND_NOW resolves every symbol at once.
  bindings=$(LD_BIND_NOW=1 LD_DEBUG=bindings "$exe" --help 2>&1 >/dev/null)
  for s in "${symbols[@]}"; do
    short=$(sed 's/.*SecurityManager[0-9]*\([a-z_]*\)ERK.*/\1/' <<< "$s")
    check "$name exports $short" 'grep -q " T $s$" <<< "$exported"'
    check "libfastrtps binds $short to $name" \
      'grep -q "binding file [^ ]*libfastrtps[^ ]* \[0\] to [^ ]*$name \[0\]: normal symbol .$s" <<< "$bindings"'
  done
done
case_name=race_fix finish
