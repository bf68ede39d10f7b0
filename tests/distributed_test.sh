#!/usr/bin/env bash
# Distributed runs on this machine over DDS (loopback and shared memory). Usage:
#   distributed_test.sh CASE BUILD_DIR SOURCE_DIR
# Each case has its own DDS domain id, so cases may run in parallel beside leftovers of others;
# every process a case starts is killed when it ends, also on failure.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"
BIN="$BUILD/bin"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
short_scenario() {  # $1 duration, $2 output file
  sed "s/^duration: .*/duration: $1/" "$SRC/scenarios/paper.yaml" > "$2"
}

case "$case_name" in
launch_matches_sim)
  "$BIN/herd_sim" "$SRC/scenarios/paper.yaml" --out "$tmp/sim" > /dev/null
  timeout "$(deadline 120)" "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain 41 --out "$tmp/dist" > "$tmp/log" 2>&1; rc=$?
  check "herd_launch exits 0" '[ $rc -eq 0 ]'
  check "summary success" 'grep -q "\"success\": true" "$tmp/dist/summary.json"'
  check "trajectory.csv identical to herd_sim, byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
  check "summary.json identical to herd_sim" 'cmp -s "$tmp/sim/summary.json" "$tmp/dist/summary.json"'
  check "output is prefixed" 'grep -q "^\[world\] " "$tmp/log" && grep -q "^\[d3\] " "$tmp/log"'
  check "no child left" '! pgrep -f "herd_.*--domain 41( |$)" > /dev/null'
  grep "steps/s" "$tmp/log"
  ;;
dynamics_and_sensing_match_sim)
  # Unicycle and double-integrator defenders, noisy, late and lossy sensing: each agent process
  # draws what it sees and the world tracks and integrates each model as herd_sim does.
  for name in paper_unicycle paper_double_integrator paper_noisy; do
    "$BIN/herd_sim" "$SRC/scenarios/$name.yaml" --out "$tmp/sim_$name" > /dev/null
    timeout 150 "$BIN/herd_launch" "$SRC/scenarios/$name.yaml" --domain 205 --out "$tmp/dist_$name" \
      --record "$tmp/$name.mcap" > "$tmp/log_$name" 2>&1; rc=$?
    check "$name: herd_launch exits 0 (rc $rc)" '[ $rc -eq 0 ]'
    check "$name: trajectory.csv identical to herd_sim" 'cmp -s "$tmp/sim_$name/trajectory.csv" "$tmp/dist_$name/trajectory.csv"'
    check "$name: summary.json identical to herd_sim" 'cmp -s "$tmp/sim_$name/summary.json" "$tmp/dist_$name/summary.json"'
    # The recording has no heading nor clamp count: the export replays the world's step for them,
    # exactly when the recording holds every command (else it says whose it lacks, from when).
    "$BIN/herd_logger" export "$tmp/$name.mcap" --out "$tmp/exported_$name" > "$tmp/export_$name.log" 2>&1; rc=$?
    check "$name: the recording exports to herd_sim's positions and velocities (rc $rc)" \
      '[ $rc -eq 0 ] && cmp -s <(cut -d, -f1-6 "$tmp/sim_$name/trajectory.csv") <(cut -d, -f1-6 "$tmp/exported_$name/trajectory.csv")'
    if grep -q "is not in the recording" "$tmp/export_$name.log"; then
      echo "note: $name: $(grep -m1 "is not in the recording" "$tmp/export_$name.log")"
    else
      check "$name: with every command recorded, the export is herd_sim's folder byte for byte" \
        'cmp -s "$tmp/sim_$name/trajectory.csv" "$tmp/exported_$name/trajectory.csv" && cmp -s "$tmp/sim_$name/summary.json" "$tmp/exported_$name/summary.json"'
    fi
  done
  check "unicycle runs write headings" 'head -1 "$tmp/dist_paper_unicycle/trajectory.csv" | grep -qx "t,id,x,y,vx,vy,heading"'
  check "the world counts clamped inputs" 'grep -q "\"turn_rate\": [1-9]" "$tmp/dist_paper_unicycle/summary.json"'
  check "no child left" '! pgrep -f "herd_.*--domain 205( |$)" > /dev/null'
  ;;
by_hand_matches_sim)
  # Every process started by hand, as on separate machines: world last, agents first. Two agents
  # read best effort, the others and the world reliably: each reader chooses, all still talk.
  scenario="$SRC/scenarios/four_defenders.yaml"
  "$BIN/herd_sim" "$scenario" --out "$tmp/sim" > /dev/null
  for j in 4 2; do start "$BIN/herd_defender" --id d$j --domain 42 --reliability best-effort; done
  for j in 3 1; do start "$BIN/herd_defender" --id d$j --domain 42; done
  start "$BIN/herd_attacker" --domain 42
  timeout "$(deadline 120)" "$BIN/herd_world" "$scenario" --domain 42 --out "$tmp/dist" > "$tmp/log" 2>&1; rc=$?
  check "herd_world exits 0" '[ $rc -eq 0 ]'
  check "trajectory.csv identical to herd_sim" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
  ok=1; for p in "${pids[@]}"; do wait "$p" || ok=0; done
  check "every agent exits 0 at the end of the run" '[ $ok -eq 1 ]'
  ;;
ids)
  setsid "$BIN/herd_world" "$SRC/scenarios/paper.yaml" --domain 43 --join-timeout 20 --log-json "$tmp/events" > "$tmp/world.log" 2>&1 &
  pids+=($!)
  timeout 30 "$BIN/herd_defender" --id d9 --domain 43 > "$tmp/unknown" 2>&1; rc=$?
  check "unknown id exits 2" '[ $rc -eq 2 ]'
  check "unknown id message" 'grep -q "unknown agent id .d9.: scenario .paper-acc2019. has the attacker and d1..d3" "$tmp/unknown"'
  start "$BIN/herd_defender" --id d1 --domain 43
  require "d1 did not join" wait_for_event "$tmp/events" agent_joined d1 20
  # The second process asks for its id as long as a restarted one would (2 s), then gives up.
  timeout 30 "$BIN/herd_defender" --id d1 --domain 43 > "$tmp/duplicate" 2>&1; rc=$?
  check "duplicate id exits 2" '[ $rc -eq 2 ]'
  check "duplicate id message" 'grep -q "agent id .d1. is already held by another process" "$tmp/duplicate"'
  timeout 10 "$BIN/herd_defender" --id attacker --domain 43 > "$tmp/role" 2>&1; rc=$?
  check "herd_defender refuses the attacker id" '[ $rc -eq 2 ] && grep -q "must be a defender id" "$tmp/role"'
  ;;
several_attackers)
  # Several attackers: herd_launch (named ids north, east) and a run started by hand (a1, a2 by
  # --id) give herd_sim's bytes; the recording exports to them too; an unknown attacker id exits 2.
  scenario="$SRC/scenarios/two_attackers_obstacles.yaml"
  "$BIN/herd_sim" "$scenario" --out "$tmp/sim" > /dev/null
  timeout "$(deadline 150)" "$BIN/herd_launch" "$scenario" --domain 190 --out "$tmp/dist" --record "$tmp/run.mcap" > "$tmp/log" 2>&1; rc=$?
  check "herd_launch of two attackers exits 0 (rc $rc)" '[ $rc -eq 0 ]'
  check "trajectory.csv identical to herd_sim, byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
  check "summary.json identical to herd_sim (attackers, teams)" 'cmp -s "$tmp/sim/summary.json" "$tmp/dist/summary.json"'
  check "each attacker process is named by its id" 'grep -q "^\[north\] " "$tmp/log" && grep -q "^\[east\] " "$tmp/log"'
  "$BIN/herd_logger" export "$tmp/run.mcap" --out "$tmp/exported" > "$tmp/export.log" 2>&1; rc=$?
  check "the recording exports to herd_sim's trajectory (rc $rc)" '[ $rc -eq 0 ] && cmp -s "$tmp/sim/trajectory.csv" "$tmp/exported/trajectory.csv"'
  [ $rc -eq 0 ] || { cat "$tmp/export.log"; grep -E '^(\[recorder\]|herd_launch)' "$tmp/log"; }
  grep "steps/s" "$tmp/log"

  scenario="$SRC/scenarios/two_attackers.yaml"
  "$BIN/herd_sim" "$scenario" --out "$tmp/sim2" > /dev/null
  for j in 6 3 5 1 4 2; do start "$BIN/herd_defender" --id d$j --domain 191; done
  start "$BIN/herd_attacker" --id a2 --domain 191
  start "$BIN/herd_attacker" --id a1 --domain 191
  timeout 30 "$BIN/herd_attacker" --id a3 --domain 191 > "$tmp/unknown" 2>&1 &
  unknown_pid=$!; pids+=($unknown_pid)
  timeout "$(deadline 150)" "$BIN/herd_world" "$scenario" --domain 191 --out "$tmp/hand" > "$tmp/hand.log" 2>&1; rc=$?
  check "herd_world with a1, a2 and six defenders by hand exits 0 (rc $rc)" '[ $rc -eq 0 ]'
  check "by hand: trajectory.csv identical to herd_sim" 'cmp -s "$tmp/sim2/trajectory.csv" "$tmp/hand/trajectory.csv"'
  wait "$unknown_pid"; rc=$?
  check "an attacker id the scenario lacks exits 2 and names the attackers (rc $rc)" \
    '[ $rc -eq 2 ] && grep -q "unknown agent id .a3.: scenario .two-attackers. has the attackers a1, a2 and d1..d6" "$tmp/unknown"'
  timeout 10 "$BIN/herd_attacker" --id d1 --domain 191 > "$tmp/role" 2>&1; rc=$?
  check "herd_attacker refuses a defender's id" '[ $rc -eq 2 ] && grep -q "must be an attacker.s id" "$tmp/role"'
  ;;
join_timeout)
  start "$BIN/herd_attacker" --domain 45
  timeout 30 "$BIN/herd_world" "$SRC/scenarios/paper.yaml" --domain 45 --join-timeout 2 > "$tmp/log" 2>&1; rc=$?
  check "world exits 2 when agents never join" '[ $rc -eq 2 ]'
  check "message names the missing ids" 'grep -q "no agent joined as d1, d2, d3" "$tmp/log"'
  check "and says how far discovery got for each" 'grep -q "  d2: its participant herd_d2 is not discovered" "$tmp/log"'
  check "and what the command reader saw" 'grep -q "the command reader has [0-9]* writers matched, [0-9]* samples lost, 0 rejected" "$tmp/log"'
  wait "${pids[0]}"; arc=$?
  check "the attacker leaves when the world gives up" '[ $arc -eq 0 ]'
  ;;
no_world)
  timeout 30 "$BIN/herd_attacker" --domain 46 --join-timeout 1 > "$tmp/log" 2>&1; rc=$?
  check "agent exits 3 when no world appears" '[ $rc -eq 3 ]'
  check "message says so" 'grep -q "no world appeared on domain 46 within 1 s" "$tmp/log"'
  ;;
silent_agent)
  # A live agent that never answers (it joined and keeps its heartbeat): the world gives up after
  # --command-timeout with exit 3 naming it, instead of hanging.
  short_scenario 60 "$tmp/s.yaml"
  start "$BIN/herd_attacker" --domain 47
  start "$BIN/herd_defender" --id d1 --domain 47
  start "$BIN/herd_defender" --id d2 --domain 47
  start "$BUILD/tests/hostile_agent" 47 d3 mute
  timeout 60 "$BIN/herd_world" "$tmp/s.yaml" --domain 47 --command-timeout 2 > "$tmp/log" 2>&1; rc=$?
  check "world exits 3 when a live agent never answers" '[ $rc -eq 3 ]'
  check "message names the silent agent" 'grep -q "within 2 s from d3; stopping" "$tmp/log"'
  ;;
realtime)
  short_scenario 3 "$tmp/s.yaml"
  timeout 60 "$BIN/herd_launch" "$tmp/s.yaml" --domain 48 --mode realtime --rate 100 --out "$tmp/rt" > "$tmp/log" 2>&1; rc=$?
  check "a 3 s real-time run is not a success: exit 1" '[ $rc -eq 1 ]'
  check "300 steps" 'grep -q "\"steps\": 300" "$tmp/rt/summary.json"'
  check "late and missing counted" 'grep -q "\"late_commands\":" "$tmp/rt/summary.json" && grep -q "late [0-9]*, missing [0-9]*" "$tmp/log"'
  secs=$(grep -o "300 steps in [0-9.]* s" "$tmp/log" | awk '{print $4}')
  check "the world keeps the wall-clock rate (3 s for 300 steps at 100 Hz, got $secs)" 'awk -v s="$secs" "BEGIN{exit !(s>2.9 && s<3.6)}"'
  ;;
interrupt)
  setsid "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain 49 --mode realtime --out "$tmp/int" --log-json "$tmp/events" > "$tmp/log" 2>&1 &
  launcher=$!; pids+=($launcher)
  require "the run did not start" wait_for_event "$tmp/events" all_joined "" "$(deadline 60)"
  kill -INT "$launcher"
  t0=$(date +%s%N)
  wait "$launcher"; rc=$?
  t1=$(date +%s%N)
  ms=$(( (t1 - t0) / 1000000 ))
  check "herd_launch exits 130 on SIGINT" '[ $rc -eq 130 ]'
  check "every child stopped within 2 s (took ${ms} ms)" '[ $ms -lt 2500 ]'
  check "nothing stays running" '! pgrep -f "herd_.*--domain 49( |$)" > /dev/null'
  check "the world wrote an interrupted run's summary: not completed, not a success" \
    'grep -q "\"completed\": false" "$tmp/int/summary.json" && grep -q "\"success\": false" "$tmp/int/summary.json"'
  check "and said INTERRUPTED" 'grep -q "^\[world\] paper-acc2019: INTERRUPTED" "$tmp/log"'
  ;;
hostile_commands)
  short_scenario 20 "$tmp/s.yaml"
  start "$BIN/herd_attacker" --domain 50
  start "$BIN/herd_defender" --id d1 --domain 50
  start "$BUILD/tests/hostile_agent" 50 d2
  start "$BIN/herd_defender" --id d3 --domain 50
  timeout "$(deadline 60)" "$BIN/herd_world" "$tmp/s.yaml" --domain 50 --out "$tmp/h" > "$tmp/log" 2>&1; rc=$?
  check "the run goes to its end despite hostile commands (exit 1: 20 s is too short to herd)" '[ $rc -eq 1 ]'
  [ $rc -eq 1 ] || tail -n 15 "$tmp/log" | sed 's/^/  world: /'
  check "2000 steps" 'grep -q "\"steps\": 2000" "$tmp/h/summary.json"'
  rejected=$(grep -o '"rejected_commands": [0-9]*' "$tmp/h/summary.json" | awk '{print $2}')
  check "NaN commands (one step in three) and the future step are rejected and counted (got $rejected)" '[ "$rejected" -ge 667 ] && [ "$rejected" -le 669 ]'
  check "the agent held still on a rejected step" 'awk -F, "\$2==\"d2\" && \$1==\"0.01\" {exit !(\$5==0 && \$6==0)}" "$tmp/h/trajectory.csv"'
  ;;
print)
  "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain 7 --print > "$tmp/out"; rc=$?
  check "--print exits 0" '[ $rc -eq 0 ]'
  check "--print gives one command per process" '[ "$(grep -c "^/" "$tmp/out")" -eq 5 ]'
  check "--print shows the defender command" 'grep -q "herd_defender --id d2 --domain 7 --join-timeout 30$" "$tmp/out"'
  check "--print starts nothing" '! pgrep -f "herd_.*--domain 7( |$)" > /dev/null'
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
finish
