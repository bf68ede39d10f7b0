#!/usr/bin/env bash
# A standby world (herd_world --standby) on one machine:
#   kill_early, kill_approach, kill_after_ts   kill -9 the primary at a point of the paper run: the
#                      standby takes it over; trajectory.csv and summary.json (less world_takeovers)
#                      are herd_sim's, byte for byte
#   sigstop            SIGSTOP the primary for 2 s, then SIGCONT: the standby took over, the primary
#                      steps down; the run is herd_sim's
#   record             a recording through a takeover exports herd_sim's run
#   takeover_times     (not in CTest) N kills at random points: the takeover time of each
#   secured_kills      (not in CTest) N secured runs, kill -9 past step 4000: herd_sim's or not
# Usage: standby_test.sh CASE BUILD_DIR SOURCE_DIR [N]. Own DDS domains; every process is killed at
# the end.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"
BIN="$BUILD/bin"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
paper="$SRC/scenarios/paper.yaml"
# One state of the paper run is four trajectory rows, about 348 bytes (5,218,387 for 15,001).
bytes_at_step() { echo $(( $1 * 348 )); }
primary_pid() { pgrep -f "herd_world .*--domain $1 " | while read -r p; do grep -qa -- "--standby" "/proc/$p/cmdline" || echo "$p"; done | head -1; }
summary_less_takeovers() {
  node -e 'const s=JSON.parse(require("fs").readFileSync(process.argv[1],"utf8")); delete s.world_takeovers; console.log(JSON.stringify(s,null,2))' "$1"
}
takeovers() { node -e 'const s=require(process.argv[1]); console.log(s.world_takeovers.map(w=>w.step+" "+w.wall_s).join(";"))' "$1"; }
same_as_sim() {  # run folder: trajectory and summary (less world_takeovers) are herd_sim's
  cmp -s "$tmp/sim/trajectory.csv" "$1/trajectory.csv" &&
    [ "$(summary_less_takeovers "$1/summary.json")" = "$(summary_less_takeovers "$tmp/sim/summary.json")" ]
}

"$BIN/herd_sim" "$paper" --out "$tmp/sim" > /dev/null
case "$case_name" in
kill_early|kill_approach|kill_after_ts)
  # Early (the defenders still far), during the approach, and after T_s = 74.19 s.
  case "$case_name" in kill_early) at=300; domain=91 ;; kill_approach) at=4000; domain=92 ;; *) at=9000; domain=93 ;; esac
  setsid "$BIN/herd_launch" "$paper" --standby --domain $domain --out "$tmp/run" > "$tmp/log" 2>&1 &
  launcher=$!; pids+=($launcher)
  require --show "$tmp/log" "the run did not reach step $at" wait_for_size "$tmp/run/trajectory.csv" "$(bytes_at_step $at)" "$(deadline 120)"
  victim=$(primary_pid $domain)
  require "the primary world's process was not found" [ -n "$victim" ]
  kill -9 "$victim"
  wait "$launcher"; rc=$?
  check "herd_launch --standby ends with the standby's code (rc $rc)" '[ $rc -eq 0 ]'
  check "herd_launch said the other world carries on" 'grep -q "herd_launch: world exited with code 137; the other world carries on" "$tmp/log"'
  t=$(takeovers "$tmp/run/summary.json")
  check "one takeover in summary.json (step, wall s: $t)" '[ -n "$t" ] && [ "${t//[^;]/}" = "" ]'
  check "trajectory.csv and summary.json (less world_takeovers) are herd_sim's, byte for byte" 'same_as_sim "$tmp/run"'
  check "no standby copy is left" '[ ! -e "$tmp/run/trajectory.standby.csv" ]'
  echo "  takeover at step, wall s: $t (primary killed past step $at)"
  grep "standby\] herd_world:" "$tmp/log" | grep -v "joining" | sed 's/^/  /' | head -5
  ;;
sigstop)
  setsid "$BIN/herd_launch" "$paper" --standby --domain 94 --out "$tmp/run" --log-json "$tmp/events" > "$tmp/log" 2>&1 &
  launcher=$!; pids+=($launcher)
  require --show "$tmp/log" "the run did not start" wait_for_size "$tmp/run/trajectory.csv" "$(bytes_at_step 2000)" 120
  victim=$(primary_pid 94)
  require "the primary world's process was not found" [ -n "$victim" ]
  kill -STOP "$victim"
  stopped=$(now_ms)
  ms=$(wait_for_event "$tmp/events" primary_silent "" 5 standby)
  check "the standby took over while the primary was stopped (${ms} ms)" '[ "$ms" -ge 0 ]'
  while [ $(( $(now_ms) - stopped )) -lt 2000 ]; do sleep 0.05; done
  kill -CONT "$victim"
  down=$(wait_for_event "$tmp/events" stepping_down "" 10 world)
  check "the old primary steps down once continued (${down} ms) and says so" '[ "$down" -ge 0 ]'
  wait "$launcher"; rc=$?
  check "the run ends normally (rc $rc)" '[ $rc -eq 0 ]'
  check "trajectory.csv and summary.json (less world_takeovers) are herd_sim's" 'same_as_sim "$tmp/run"'
  grep "stepping down\|takes the run over" "$tmp/log" | sed 's/^/  /'
  ;;
record)
  setsid "$BIN/herd_launch" "$paper" --standby --domain 95 --out "$tmp/run" --record "$tmp/run.mcap" > "$tmp/log" 2>&1 &
  launcher=$!; pids+=($launcher)
  require "the run did not start" wait_for_size "$tmp/run/trajectory.csv" "$(bytes_at_step 3000)" 120
  victim=$(primary_pid 95)
  require "the primary world's process was not found" [ -n "$victim" ]
  kill -9 "$victim"
  wait "$launcher"; rc=$?
  check "the run ends normally (rc $rc)" '[ $rc -eq 0 ]'
  "$BIN/herd_logger" export "$tmp/run.mcap" --out "$tmp/exported" > /dev/null 2> "$tmp/export.err"; rc=$?
  cat "$tmp/export.err"
  check "the recording through the takeover exports (rc $rc)" '[ $rc -eq 0 ]'
  check "herd_sim's trajectory, byte for byte: no gap" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/exported/trajectory.csv"'
  check "and herd_sim's summary (less world_takeovers)" \
    '[ "$(summary_less_takeovers "$tmp/exported/summary.json")" = "$(summary_less_takeovers "$tmp/sim/summary.json")" ]'
  ;;
takeover_times)
  n="${4:-20}"
  for i in $(seq "$n"); do
    at=$(( (RANDOM % 12000) + 300 ))
    rm -rf "$tmp/run"
    setsid "$BIN/herd_launch" "$paper" --standby --domain $((96 + i % 2)) --out "$tmp/run" > "$tmp/log" 2>&1 &
    launcher=$!
    wait_for_size "$tmp/run/trajectory.csv" "$(bytes_at_step $at)" 120 > /dev/null
    kill -9 "$(primary_pid $((96 + i % 2)))"
    wait "$launcher"
    t=$(takeovers "$tmp/run/summary.json" 2> /dev/null)
    same_as_sim "$tmp/run" && same=identical || same=DIFFERENT
    echo "kill $i past step $at: takeover at ${t:-none}, run $same"
    if [ $same = DIFFERENT ]; then  # kept for a look
      keep="${TMPDIR:-/tmp}/standby_different_$i"; rm -rf "$keep"; cp -r "$tmp/run" "$keep"; cp "$tmp/log" "$keep/launch.log"
      echo "  kept in $keep"
    fi
  done
  exit 0
  ;;
secured_kills)
  # N secured runs (a keystore with --standby), kill -9 of the primary past step 4000: whether each
  # is herd_sim's, and how often the standby and the agents renewed a stuck handshake.
  n="${4:-10}"
  "$SRC/tools/security/make-keys.sh" "$tmp/keys" --defenders 3 --standby > /dev/null || exit 1
  for i in $(seq "$n"); do
    rm -rf "$tmp/run"
    rm -f "$tmp/events"
    setsid "$BIN/herd_launch" "$paper" --standby --security "$tmp/keys" --domain 98 --out "$tmp/run" --log-json "$tmp/events" > "$tmp/log" 2>&1 &
    launcher=$!
    wait_for_size "$tmp/run/trajectory.csv" "$(bytes_at_step 4000)" 120 > /dev/null
    kill -9 "$(primary_pid 98)"
    wait "$launcher"; rc=$?
    same_as_sim "$tmp/run" && same=identical || same=DIFFERENT
    echo "kill $i: rc $rc, run $same, standby renewals $(count_events "$tmp/events" participant_renewed "" standby), agent renewals $(grep -v '"process":"\(world\|standby\)"' "$tmp/events" | count_events /dev/stdin participant_renewed)"
    if [ $same = DIFFERENT ]; then
      keep="${TMPDIR:-/tmp}/secured_standby_different_$i"; rm -rf "$keep"; cp -r "$tmp/run" "$keep"; cp "$tmp/log" "$keep/launch.log"
      echo "  kept in $keep"
    fi
  done
  exit 0
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
finish
