#!/usr/bin/env bash
# ThreadSanitizer over the node tests: the nodes, the launcher, the logger and herd_sim built with
# -fsanitize=thread (Debug, -O1, line tables) in their own build folder, then multi-process cases
# of the test scripts run on that build. Every process writes its reports to a file of its own;
# any report, or a case that fails, fails the run. Fast DDS itself is not instrumented:
# tools/tsan.supp holds what is suppressed inside it, each entry with its reason (docs/checks.md).
#   tools/tsan.sh [BUILD_DIR]   (default build-tsan beside build/)
# The cases use the same domain ids as CTest's: never run this beside the test suite.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build-tsan}
targets=(herd_sim herd_world herd_attacker herd_defender herd_launch herd_logger hostile_agent)
# Cases whose deadlines allow the sanitizer's slowdown (about 5x): lockstep runs that must equal
# herd_sim byte for byte, by hand and launched, an agent lost and one that rejoins, a standby's
# takeover, an interrupted launch, a hostile agent's commands, and a recording.
cases=("distributed_test.sh launch_matches_sim" "distributed_test.sh by_hand_matches_sim"
       "distributed_test.sh several_attackers" "distributed_test.sh interrupt"
       "distributed_test.sh hostile_commands" "fault_test.sh agent_loss" "fault_test.sh rejoin"
       "standby_test.sh kill_approach" "logger_test.sh record_export")
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 \
    -DCMAKE_CXX_FLAGS="-O1 -fsanitize=thread -fno-omit-frame-pointer -Wno-tsan" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" > /dev/null
fi
cmake --build "$build" -j2 --target "${targets[@]}"
reports="$build/tsan-reports"
rm -rf "$reports"; mkdir -p "$reports"
# The cases' hang guards (a run's timeout, a premise's wait: tests/lib.sh) stretched 4x for the
# sanitizer's slowdown, which nine processes on 2 cores make larger (docs/checks.md).
export HERDING_TEST_SLOWDOWN=4
export TSAN_OPTIONS="suppressions=$root/tools/tsan.supp log_path=$reports/tsan second_deadlock_stack=1 history_size=4"
failed=()
for c in "${cases[@]}"; do
  read -r script case_name <<< "$c"
  log="$reports/${script%.sh}_$case_name.log"
  if ! bash "$root/tests/$script" "$case_name" "$build" "$root" > "$log" 2>&1; then
    failed+=("${script%.sh} $case_name")
    tail -n 30 "$log"
  fi
done
mapfile -t found < <(grep -l "WARNING: ThreadSanitizer" "$reports"/tsan.* 2>/dev/null || true)
for f in "${found[@]}"; do
  echo "== $f"; awk '/WARNING: ThreadSanitizer/ {p = 1} p && n++ < 60' "$f"
done
if [ ${#failed[@]} -gt 0 ] || [ ${#found[@]} -gt 0 ]; then
  echo "tsan: ${#failed[@]} of ${#cases[@]} cases failed${failed:+ (${failed[*]})}; ${#found[@]} processes reported"
  exit 1
fi
echo "tsan: ${#cases[@]} of ${#cases[@]} cases passed, no report (ThreadSanitizer)"
