#!/usr/bin/env bash
# Faults on one machine: an agent killed with -9 (lost, re-formed, rejoined), the world killed with
# -9 (agents exit 3, or wait for a new world), and a clean shutdown that leaves no shared memory.
# Usage: fault_test.sh CASE BUILD_DIR SOURCE_DIR [RELIABILITY]. Own DDS domains; every process is
# killed at the end. RELIABILITY (reliable, the default, or best-effort) is passed to every process;
# best-effort cases use domains 100 higher, so both variants may run side by side.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"; reliability="${4:-reliable}"
BIN="$BUILD/bin"
rel=(--reliability "$reliability")
off=0; [ "$reliability" = reliable ] || off=100
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
agents() {  # $1 domain; starts the attacker and d1..d3 (their pids in $pid_attacker, $pid_d1..)
  for id in attacker d1 d2 d3; do
    if [ $id = attacker ]; then cmd=("$BIN/herd_attacker" "${rel[@]}"); else cmd=("$BIN/herd_defender" "${rel[@]}" --id $id); fi
    start "${cmd[@]}" --domain "$1"
    eval "pid_$id=${pids[-1]}"
  done
}
# The angle (deg) at the attacker between d2 and d3, and their distances to it, at the end of a
# trajectory.csv: the arc of the two survivors of d1 is Delta = 100 deg wide at R_ad = 0.55 m
# (with all three, d2 and d3 are Delta / 2 = 50 deg apart).
final_arc() {
  awk -F, '$2=="attacker"{ax=$3;ay=$4} $2=="d2"{x2=$3;y2=$4} $2=="d3"{x3=$3;y3=$4}
    END{a=atan2(y2-ay,x2-ax); b=atan2(y3-ay,x3-ax); d=(a-b)*180/3.14159265358979; if(d<0)d=-d; if(d>180)d=360-d;
        printf "%.1f %.3f %.3f", d, sqrt((x2-ax)^2+(y2-ay)^2), sqrt((x3-ax)^2+(y3-ay)^2)}' "$1"
}
# How long (simulated s) after the loss at $2 d2 and d3 first hold the two-defender arc.
reform_report() {
  awk -F, -v tl="$2" '
    $2=="attacker"{t=$1; ax=$3; ay=$4}
    $2=="d2"{x2=$3; y2=$4}
    $2=="d3"{x3=$3; y3=$4;
      if (t+0 <= tl+0 || done) next;
      a=atan2(y2-ay,x2-ax); b=atan2(y3-ay,x3-ax); d=(a-b)*180/3.14159265358979; if(d<0)d=-d; if(d>180)d=360-d;
      r2=sqrt((x2-ax)^2+(y2-ay)^2); r3=sqrt((x3-ax)^2+(y3-ay)^2);
      if (d>95 && d<105 && r2>0.5 && r2<0.6 && r3>0.5 && r3<0.6) { printf "%.2f", t-tl; done=1 } }
    END{ if(!done) printf "-1" }' "$1"
}

case "$case_name" in
agent_loss)
  # d1 is lost: d2 and d3 move up (from 0 and +Delta/2 to -Delta/2 and +Delta/2 of a two-defender arc).
  agents $((51 + off))
  start "$BIN/herd_world" "${rel[@]}" "$SRC/scenarios/paper.yaml" --domain $((51 + off)) --out "$tmp/run"
  world=${pids[-1]}
  require "the run did not start" wait_for_steps "$tmp/run" "$(deadline 60)"
  kill -9 "$pid_d1"
  wait "$world"; rc=$?
  check "the run goes on to its end without d1 (exit $rc)" '[ $rc -eq 0 ] || [ $rc -eq 1 ]'
  check "15000 steps, completed" 'grep -q "\"steps\": 15000" "$tmp/run/summary.json" && grep -q "\"completed\": true" "$tmp/run/summary.json"'
  t_lost=$(node -e 'const s=require(process.argv[1]); const e=s.lost_agents.find(x=>x.id==="d1"); console.log(e?e.t:"")' "$tmp/run/summary.json")
  check "the summary records d1 as lost at t = $t_lost s" '[ -n "$t_lost" ]'
  read -r angle r2 r3 < <(final_arc "$tmp/run/trajectory.csv")
  check "d2 and d3 took the two-defender arc: ${angle} deg apart (Delta = 100), ${r2} and ${r3} m from the attacker (R_ad = 0.55)" \
    'awk -v a="$angle" -v p="$r2" -v q="$r3" "BEGIN{exit !(a>95 && a<105 && p>0.5 && p<0.6 && q>0.5 && q<0.6)}"'
  reform=$(reform_report "$tmp/run/trajectory.csv" "$t_lost")
  check "they held it ${reform} s (simulated) after the loss" 'awk -v r="$reform" "BEGIN{exit !(r>=0)}"'
  echo "  re-form: d2 and d3 ${angle} deg apart at the end; on the 2-defender arc ${reform} s (simulated) after d1 was lost at t = ${t_lost} s"
  ;;
detection)
  agents $((52 + off))
  setsid "$BIN/herd_world" "${rel[@]}" "$SRC/scenarios/paper.yaml" --domain $((52 + off)) --out "$tmp/run" --log-json "$tmp/events" > "$tmp/world.log" 2>&1 &
  world=$!; pids+=($world)
  require "the run did not start" wait_for_steps "$tmp/run" "$(deadline 60)"
  kill -9 "$pid_d2"
  ms=$(wait_for_event "$tmp/events" agent_lost d2 5)
  check "the world notices the loss within 1 s (took ${ms} ms)" '[ "$ms" -ge 0 ] && [ "$ms" -le 1000 ]'
  echo "  detection: ${ms} ms from kill -9 to the world's 'lost'"
  wait "$world"
  stall=$(grep -o "max [0-9.e+]* us" "$tmp/world.log" | awk '{printf "%d", $2/1000}')
  check "no lockstep step stalled longer than 1 s (longest ${stall} ms)" '[ -n "$stall" ] && [ "$stall" -le 1000 ]'
  grep "lost" "$tmp/world.log" | sed 's/^/  /'
  ;;
rejoin)
  # A longer run (40,000 lockstep steps, about 10 s) so the restarted process finds it going.
  sed "s/^duration: .*/duration: 400/" "$SRC/scenarios/paper.yaml" > "$tmp/long.yaml"
  agents $((53 + off))
  setsid "$BIN/herd_world" "${rel[@]}" "$tmp/long.yaml" --domain $((53 + off)) --out "$tmp/run" --log-json "$tmp/events" > "$tmp/world.log" 2>&1 &
  world=$!; pids+=($world)
  require "the run did not start" wait_for_steps "$tmp/run" "$(deadline 60)"
  kill -9 "$pid_d2"
  require "the world did not notice d2's loss" wait_for_event "$tmp/events" agent_lost d2 5
  start "$BIN/herd_defender" "${rel[@]}" --id d2 --domain $((53 + off))
  ms=$(wait_for_event "$tmp/events" agent_rejoined d2 5)
  # Measured 0.4-0.9 s (docs/reliability.md); 3 s leaves room for a loaded machine.
  check "a defender restarted with the same id rejoins within 3 s (took ${ms} ms)" '[ "$ms" -ge 0 ] && [ "$ms" -le 3000 ]'
  echo "  rejoin: ${ms} ms from the restart to the world's 'rejoined'"
  wait "$world"; rc=$?
  check "the run ends normally (exit $rc)" '[ $rc -eq 0 ] || [ $rc -eq 1 ]'
  # Others may be listed too: a world held up by the killed agent's shared-memory port (its 1 s
  # health check) once went silent long enough for every agent to be lost and back.
  rejoined=$(node -e 'const s=require(process.argv[1]); console.log(s.rejoined_agents.map(x=>x.id).join(" "))' "$tmp/run/summary.json")
  check "the summary records the rejoin (rejoined: ${rejoined})" '[[ " $rejoined " == *" d2 "* ]]'
  ;;
world_loss)
  for id in attacker d1 d2 d3; do
    if [ $id = attacker ]; then cmd=("$BIN/herd_attacker" "${rel[@]}"); else cmd=("$BIN/herd_defender" "${rel[@]}" --id $id); fi
    setsid "${cmd[@]}" --domain $((54 + off)) > "$tmp/$id.log" 2>&1 &
    pids+=($!); eval "pid_$id=$!"
  done
  start "$BIN/herd_world" "${rel[@]}" "$SRC/scenarios/paper.yaml" --domain $((54 + off)) --out "$tmp/run"
  world=${pids[-1]}
  require "the run did not start" wait_for_steps "$tmp/run" "$(deadline 60)"
  t0=$(now_ms)
  kill -9 "$world"
  # When each agent says the world vanished (its notice), polled in its log every 10 ms; the
  # exit follows once its participant is torn down, which Fast DDS can hold up by 1-3 s while it
  # sends goodbyes into the dead world's shared-memory port (health checks of 1 s each).
  declare -A noticed=()
  while [ ${#noticed[@]} -lt 4 ] && [ $(( $(now_ms) - t0 )) -lt 5000 ]; do
    for id in attacker d1 d2 d3; do
      [ -z "${noticed[$id]:-}" ] && grep -q "the world vanished at step [0-9]* and did not come back" "$tmp/$id.log" \
        && noticed[$id]=$(( $(now_ms) - t0 ))
    done
    sleep 0.01
  done
  for id in attacker d1 d2 d3; do
    eval "p=\$pid_$id"
    wait "$p"; rc=$?
    ms=$(( $(now_ms) - t0 ))
    n="${noticed[$id]:-never}"
    check "$id notices within 2 s of the world's death (${n} ms)" '[ "$n" != never ] && [ "$n" -le 2000 ]'
    check "$id exits 3 (code $rc, ${ms} ms after the kill)" '[ $rc -eq 3 ] && [ $ms -le 6000 ]'
    echo "  world loss: $id noticed after ${n} ms, exited $rc after ${ms} ms"
  done
  ;;
wait_for_world)
  for id in attacker d1 d2 d3; do
    if [ $id = attacker ]; then cmd=("$BIN/herd_attacker" "${rel[@]}"); else cmd=("$BIN/herd_defender" "${rel[@]}" --id $id); fi
    setsid "${cmd[@]}" --domain $((55 + off)) --wait-for-world >> "$tmp/agents.log" 2>&1 &
    pids+=($!)
  done
  start "$BIN/herd_world" "${rel[@]}" "$SRC/scenarios/paper.yaml" --domain $((55 + off)) --out "$tmp/first"
  require "the first run did not start" wait_for_steps "$tmp/first" "$(deadline 60)"
  kill -9 "${pids[-1]}"
  # Each agent says so once its fresh participant exists. A world started by hand runs `fastdds shm
  # clean`, which could delete the port of a participant being made at that moment: start it after.
  require --show "$tmp/agents.log" "the agents did not all wait for a new world" wait_for_lines "$tmp/agents.log" "waiting for a new world" 4 20
  timeout 60 "$BIN/herd_world" "${rel[@]}" "$SRC/scenarios/paper.yaml" --domain $((55 + off)) --out "$tmp/second" > "$tmp/second.log" 2>&1; rc=$?
  check "agents with --wait-for-world join a new world, which runs to success" '[ $rc -eq 0 ] && grep -q "\"success\": true" "$tmp/second/summary.json"'
  ;;
shutdown)
  setsid "$BIN/herd_launch" "${rel[@]}" "$SRC/scenarios/paper.yaml" --domain $((56 + off)) --mode realtime --log-json "$tmp/events" > "$tmp/log" 2>&1 &
  launcher=$!; pids+=($launcher)
  require "the run did not start" wait_for_event "$tmp/events" all_joined "" 60
  # The shared memory of this launch: what its processes have mapped (other tests' processes on
  # this host make and leave their own files meanwhile).
  mapped=$(for p in $(pgrep -f "herd_.*--domain $((56 + off))( |$)"); do
             grep -o "/dev/shm/[^ ]*" "/proc/$p/maps" 2>/dev/null
           done | sort -u)
  check "the launch's processes map shared memory (the check below has files to check)" '[ -n "$mapped" ]'
  kill -INT "$launcher"
  t0=$(now_ms)
  wait "$launcher"; rc=$?
  ms=$(( $(now_ms) - t0 ))
  check "SIGINT stops herd_launch and every child within 2 s (${ms} ms, exit $rc)" '[ $rc -eq 130 ] && [ $ms -le 2000 ]'
  echo "  shutdown: ${ms} ms from SIGINT to the launcher's exit"
  check "nothing stays running" '! pgrep -f "herd_.*--domain $((56 + off))( |$)" > /dev/null'
  leftover=""
  for f in $mapped; do
    [ -e "$f" ] || continue
    fuser -s "$f" 2>/dev/null && continue   # shared with another test's live process
    leftover="$leftover ${f#/dev/shm/}"
  done
  check "no shared-memory file of the launch stays behind (${leftover:-none})" '[ -z "$leftover" ]'
  ;;
launch_agent_loss|launch_respawn)
  # Under herd_launch an agent's death is the world's to handle: the run goes on (and with
  # --respawn the agent is started again and rejoins); only the world's end ends the launch.
  domain=$((57 + off)); [ "$case_name" = launch_respawn ] && domain=$((58 + off))
  flags=(); [ "$case_name" = launch_respawn ] && flags=(--respawn)
  sed "s/^duration: .*/duration: 300/" "$SRC/scenarios/paper.yaml" > "$tmp/long.yaml"
  setsid "$BIN/herd_launch" "${rel[@]}" "$tmp/long.yaml" --domain $domain --out "$tmp/run" --log-json "$tmp/events" "${flags[@]}" > "$tmp/log" 2>&1 &
  launcher=$!; pids+=($launcher)
  require "the run did not start" wait_for_steps "$tmp/run" "$(deadline 60)"
  victim=$(pgrep -f "herd_defender --id d1 --domain $domain ")
  require "d1's process was not found" [ -n "$victim" ]
  kill -9 $victim
  wait "$launcher"; rc=$?
  check "herd_launch ends with the world's exit code (rc $rc)" '[ $rc -eq 0 ] || [ $rc -eq 1 ]'
  check "it said the world goes on without d1" 'grep -q "herd_launch: d1 exited with code 137; the world goes on without it" "$tmp/log"'
  check "the run completed (30000 steps)" 'grep -q "\"completed\": true" "$tmp/run/summary.json" && grep -q "\"steps\": 30000" "$tmp/run/summary.json"'
  lost=$(node -e 'const s=require(process.argv[1]); console.log(s.lost_agents.map(x=>x.id).join(" "))' "$tmp/run/summary.json")
  rejoined=$(node -e 'const s=require(process.argv[1]); console.log(s.rejoined_agents.map(x=>x.id).join(" "))' "$tmp/run/summary.json")
  check "the summary records d1 as lost (lost: ${lost})" '[[ " $lost " == *" d1 "* ]]'
  if [ "$case_name" = launch_respawn ]; then
    check "d1 was started again" 'grep -q "herd_launch: started d1 again" "$tmp/log"'
    check "and rejoined (rejoined: ${rejoined})" '[[ " $rejoined " == *" d1 "* ]]'
    check "the restarted d1 saw the end of the run" '[ "$(count_events "$tmp/events" run_ended d1 d1)" -eq 1 ]'
  else
    check "nothing rejoined (rejoined: ${rejoined:-none})" '[ -z "$rejoined" ]'
  fi
  grep "herd_launch:\|lost\|rejoined" "$tmp/log" | sed 's/^/  /'
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
finish
