#!/usr/bin/env bash
# The unit tests and the protocol simulator under AddressSanitizer and UndefinedBehaviorSanitizer
# (Debug with line tables, -O1), in their own build folder. Any report fails the run.
#   tools/sanitize.sh [BUILD_DIR]   (default build-sanitize beside build/)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build-sanitize}
tests=(blending_test neighbour_grid_test super_ellipse_test formation_field_test attacker_controller_test
       arc_formation_test finite_time_control_test scenario_loader_test scenario_test world_test
       safety_metrics_test defender_controller_test min_cost_assignment_test team_assignment_test
       random_scenario_test protocol_messages_test world_protocol_test world_run_copy_test world_roles_test
       agent_protocol_test state_read_gate_test outbox_test takeover_rule_test participant_renewal_test
       run_events_test scene_test mcap_file_test run_export_test protocol_sim_test)
# The simulator's named cases and one shard of each sweep (256 seeds each): the sweeps are the
# same code over more seeds, and the whole set takes an hour under the sanitizers.
sim_filter='ProtocolSim.*:Seeds/SeedShard.EveryPropertyHolds/0:SeveralAttackers/SeedShard.EveryPropertyHolds/0'
sim_filter+=':Seeds/WellBehavedShard.EveryPropertyHoldsWithoutAllowances/0:Seeds/WholeRun.MatchesHerdSim/0'
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 \
    -DCMAKE_CXX_FLAGS="-O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
fi
cmake --build "$build" -j2 --target "${tests[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Two at a time (the units are single-threaded and share nothing), the simulator first: it takes
# the longest.
run_one() {  # TEST: its log in $build/TEST.log, its exit code in $build/TEST.rc
  local filter=()
  [ "$1" = protocol_sim_test ] && filter=(--gtest_filter="$sim_filter")
  (cd "$root" && "$build/tests/$1" --gtest_brief=1 "${filter[@]}" > "$build/$1.log" 2>&1)
  echo $? > "$build/$1.rc"
}
ordered=(protocol_sim_test)
for t in "${tests[@]}"; do [ "$t" = protocol_sim_test ] || ordered+=("$t"); done
for t in "${ordered[@]}"; do
  rm -f "$build/$t.rc"
  run_one "$t" &
  while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n || true; done
done
wait
failed=()
for t in "${tests[@]}"; do
  if [ "$(cat "$build/$t.rc" 2>/dev/null)" != 0 ]; then
    failed+=("$t")
    tail -n 40 "$build/$t.log"
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "sanitize: ${#failed[@]} of ${#tests[@]} failed: ${failed[*]}"
  exit 1
fi
echo "sanitize: ${#tests[@]} of ${#tests[@]} clean (ASan + UBSan)"
