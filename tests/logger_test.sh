#!/usr/bin/env bash
# herd_logger end to end: record, export, an independent MCAP reader, play, a stalled recorder,
# kill -9, bad input, and the live tools. Usage: logger_test.sh CASE BUILD_DIR SOURCE_DIR. Each
# case has its own DDS domain ids; every process a case starts is killed when it ends.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"
BIN="$BUILD/bin"
READER="$SRC/tests/mcap_reader/read_mcap.mjs"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
need_reader() {
  if [ ! -d "$SRC/tests/mcap_reader/node_modules/@mcap/core" ]; then
    echo "FAIL: @mcap/core is not installed (tools/test.sh installs it)"; exit 1
  fi
}
recorded_run() {  # $1 domain, $2 mcap, $3 run dir
  timeout "$(deadline 120)" "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain "$1" --out "$3" --record "$2" > "$tmp/launch_$1.log" 2>&1
}

case "$case_name" in
record_export)
  "$BIN/herd_sim" "$SRC/scenarios/paper.yaml" --out "$tmp/sim" > /dev/null
  recorded_run 61 "$tmp/run.mcap" "$tmp/dist"; rc=$?
  check "herd_launch --record exits 0" '[ $rc -eq 0 ]'
  check "the recorder reports received = written" 'grep -Eq "\[recorder\] herd_logger: ([0-9]+) samples received, \1 written" "$tmp/launch_61.log"'
  "$BIN/herd_logger" export "$tmp/run.mcap" --out "$tmp/exported" > /dev/null 2> "$tmp/export.err"; rc=$?
  cat "$tmp/export.err"
  check "export exits 0" '[ $rc -eq 0 ]'
  check "exported trajectory.csv equals herd_sim's byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/exported/trajectory.csv"'
  check "exported summary.json equals herd_sim's" 'cmp -s "$tmp/sim/summary.json" "$tmp/exported/summary.json"'
  # A rare failure here was never explained: show how they differ when they do.
  cmp -s "$tmp/sim/summary.json" "$tmp/exported/summary.json" || diff "$tmp/sim/summary.json" "$tmp/exported/summary.json" | head -20
  check "and says nothing of missing commands" '! grep -q "no command of" "$tmp/export.err"'
  grep "steps/s" "$tmp/launch_61.log" | sed 's/^/  /'
  # A recorder that never heard an agent (a stuck secured handshake did that, 2 of 6 runs): the
  # trajectory is still the run's (it comes from the states), the summary's command figures are
  # not, and export says so by name.
  need_reader
  node "$READER" without "$tmp/run.mcap" d2 "$tmp/without_d2.mcap" > /dev/null
  "$BIN/herd_logger" export "$tmp/without_d2.mcap" --out "$tmp/exported_without" > /dev/null 2> "$tmp/export_without.err"; rc=$?
  cat "$tmp/export_without.err"
  check "a recording without d2's commands exports (rc $rc) the same trajectory" '[ $rc -eq 0 ] && cmp -s "$tmp/sim/trajectory.csv" "$tmp/exported_without/trajectory.csv"'
  check "and warns that d2's commands are missing, naming no other agent" \
    'grep -q "warning: .*without_d2.mcap: no command of d2 is in the recording (15000 steps alive" "$tmp/export_without.err" && [ "$(grep -c "no command of" "$tmp/export_without.err")" = 1 ]'
  ;;
scene)
  # The scene channel: every message validates against Foxglove's published SceneUpdate schema
  # (ajv), the recorded schema is that schema, and every agent sits where trajectory.csv says, at
  # every 10th step; with two attackers too (their own ids and team colours).
  need_reader
  [ -d "$SRC/tests/mcap_reader/node_modules/ajv" ] || { echo "FAIL: ajv is not installed (tools/test.sh installs it)"; exit 1; }
  for scenario in paper two_attackers; do
    domain=$([ $scenario = paper ] && echo 192 || echo 193)
    sed "s/^duration: .*/duration: 40/" "$SRC/scenarios/$scenario.yaml" > "$tmp/$scenario.yaml"  # 40 s: 401 scenes
    timeout 150 "$BIN/herd_launch" "$tmp/$scenario.yaml" --domain $domain --out "$tmp/$scenario" --record "$tmp/$scenario.mcap" > "$tmp/launch_$scenario.log" 2>&1; rc=$?
    check "$scenario: a recorded 40 s run ends (rc $rc: 1, not herded yet)" '[ $rc -eq 1 ] && [ -s "$tmp/$scenario/trajectory.csv" ]'
    node "$SRC/tests/mcap_reader/check_scene.mjs" "$tmp/$scenario.mcap" "$tmp/$scenario/trajectory.csv" > "$tmp/scene_$scenario.json" 2> "$tmp/scene_$scenario.err"; rc=$?
    cat "$tmp/scene_$scenario.err"
    check "$scenario: every scene message validates against @foxglove/schemas' SceneUpdate (rc $rc)" '[ $rc -eq 0 ]'
    check "$scenario: the recorded schema is Foxglove's, byte for byte as JSON" '[ "$(json "j.sameSchema" < "$tmp/scene_$scenario.json")" = true ]'
    check "$scenario: 401 scenes, the last at t = 40, every agent where trajectory.csv has it ($(json "j.agentsChecked" < "$tmp/scene_$scenario.json") positions)" \
      '[ "$(json "j.statesMatched+\" \"+j.lastTime" < "$tmp/scene_$scenario.json")" = "401 40" ]'
  done
  ;;
independent_reader)
  need_reader
  recorded_run 62 "$tmp/run.mcap" "$tmp/dist"
  samples=$(grep -Eo "[0-9]+ written" "$tmp/launch_62.log" | awk '{print $1}')
  scenes=$(grep -Eo "and [0-9]+ scene messages" "$tmp/launch_62.log" | awk '{print $2}')
  written=$(( ${samples:-0} + ${scenes:-0} ))
  node "$READER" indexed "$tmp/run.mcap" > "$tmp/indexed.json"; rc=$?
  check "@mcap/core opens the file through its summary and indexes" '[ $rc -eq 0 ]'
  check "it lists the four schemas (omgidl)" '[ "$(json "j.schemas.filter(s=>s.endsWith(\"(omgidl)\")).length" < "$tmp/indexed.json")" = 4 ]'
  check "it lists the four channels (cdr)" '[ "$(json "j.channels.filter(c=>c.endsWith(\"(cdr)\")).length" < "$tmp/indexed.json")" = 4 ]'
  count=$(json "j.messages" < "$tmp/indexed.json")
  check "its message count ($count) equals what the recorder wrote ($written)" '[ -n "$written" ] && [ "$count" = "$written" ]'
  check "the statistics record agrees" '[ "$(json "j.statistics_messages" < "$tmp/indexed.json")" = "$written" ]'
  check "15001 world states at least (one per step)" '[ "$(json "j.per_channel[\"herding/world_state\"]" < "$tmp/indexed.json")" -ge 15001 ]'
  check "and the scene channel (foxglove.SceneUpdate, jsonschema, json): 1501 scenes" '[ "$(json "j.schemas.includes(\"foxglove.SceneUpdate (jsonschema)\")+\" \"+j.channels.includes(\"/scene (json)\")+\" \"+j.per_channel[\"/scene\"]" < "$tmp/indexed.json")" = "true true 1501" ]'
  node "$READER" stream "$tmp/run.mcap" > "$tmp/stream.json"
  check "the streaming reader agrees and sees the end" '[ "$(json "j.messages+\" \"+j.complete" < "$tmp/stream.json")" = "$written true" ]'
  ;;
play_rerecord)
  recorded_run 63 "$tmp/a.mcap" "$tmp/dist"
  start "$BIN/herd_logger" record -o "$tmp/b.mcap" --domain 64
  recorder=${pids[0]}
  # play waits for a reader of each topic it plays before it starts.
  timeout 120 "$BIN/herd_logger" play "$tmp/a.mcap" --domain 64 > "$tmp/play.log" 2>&1; rc=$?
  check "play exits 0" '[ $rc -eq 0 ]'
  [ $rc -eq 0 ] || kill -INT "$recorder"  # no end of run will come
  wait "$recorder"
  "$BIN/herd_logger" info "$tmp/a.mcap" | grep "^  channel" | sed 's/^ *//' > "$tmp/a.info"
  "$BIN/herd_logger" info "$tmp/b.mcap" | grep "^  channel" | sed 's/^ *//' > "$tmp/b.info"
  # Diagnostics are best effort on the wire: a replay loses some when the recorder falls behind
  # (1 of 45,000 in one CI run; 2,372 of 45,000 with two busy loops beside the test, as play
  # catches up after a blocked reliable write). The reliable topics must match exactly;
  # diagnostics must be there, 90% of them at least.
  check "the second recording has the same channels, and the same counts on reliable topics" \
    'diff <(grep -v diagnostics "$tmp/a.info") <(grep -v diagnostics "$tmp/b.info")'
  echo "  diagnostics: $(grep diagnostics "$tmp/a.info" | grep -o "[0-9]* messages") recorded, $(grep diagnostics "$tmp/b.info" | grep -o "[0-9]* messages") re-recorded"
  check "diagnostics counts within 10%" \
    'paste <(grep diagnostics "$tmp/a.info" | grep -o "[0-9]* messages") <(grep diagnostics "$tmp/b.info" | grep -o "[0-9]* messages") | awk "{exit !(\$1 > 0 && \$3 >= 0.9 * \$1 && \$3 <= \$1)}"'
  "$BIN/herd_logger" export "$tmp/a.mcap" --out "$tmp/ea" > /dev/null
  "$BIN/herd_logger" export "$tmp/b.mcap" --out "$tmp/eb" > /dev/null
  grep -h "steps/s" "$tmp"/launch_*.log | sed 's/^/  /'
  check "and the same run" 'cmp -s "$tmp/ea/trajectory.csv" "$tmp/eb/trajectory.csv" && cmp -s "$tmp/ea/summary.json" "$tmp/eb/summary.json"'
  cmp -s "$tmp/ea/summary.json" "$tmp/eb/summary.json" || diff "$tmp/ea/summary.json" "$tmp/eb/summary.json" | head -20
  cmp "$tmp/ea/trajectory.csv" "$tmp/eb/trajectory.csv" | head -3
  ;;
stalled_recorder)
  # A recorder of herd_launch --record descheduled (SIGSTOP, then SIGCONT) while the run goes on:
  # for a few states it loses none (the world's writer history, 1024 states with --wait-readers,
  # must also cover the recorder's catching up, 600 did not always at 2,000 steps/s); for more, it
  # names the states it lacks and export refuses the file, naming them too. A recorder still busy
  # at the end of the run is given the time to finish its file.
  steps_bytes() { echo $(( $1 * 348 )); }  # a paper state is four trajectory rows, 348 bytes
  stalled() {  # NAME DURATION_S: a paper run of that length with its recorder; its launcher's pid
    sed "s/^duration: .*/duration: $2/" "$SRC/scenarios/paper.yaml" > "$tmp/$1.yaml"
    "$BIN/herd_sim" "$tmp/$1.yaml" --out "$tmp/sim_$1" > /dev/null; sim_rc=$?  # 1: not herded yet
    setsid "$BIN/herd_launch" "$tmp/$1.yaml" --domain 68 --out "$tmp/$1" --record "$tmp/$1.mcap" > "$tmp/launch_$1.log" 2>&1 &
    launcher=$!; pids+=($launcher)
  }
  recorder_of() { pgrep -f "herd_logger record -o $tmp/$1.mcap"; }
  stop_for_steps() {  # NAME FROM TO: SIGSTOP its recorder once the run is at step FROM, SIGCONT at TO
    require --show "$tmp/launch_$1.log" "$1: the run did not reach step $2" wait_for_size "$tmp/$1/trajectory.csv" "$(steps_bytes "$2")" 120
    recorder=$(recorder_of "$1")
    require "$1: the recorder's process was not found" [ -n "$recorder" ]
    kill -STOP "$recorder"
    wait_for_size "$tmp/$1/trajectory.csv" "$(steps_bytes "$3")" 120 || echo "note: $1: the run did not reach step $3"
    kill -CONT "$recorder"
  }
  exported() {  # NAME: export's exit code; its stderr in $tmp/export_NAME.err
    "$BIN/herd_logger" export "$tmp/$1.mcap" --out "$tmp/exported_$1" > /dev/null 2> "$tmp/export_$1.err"
  }

  stalled within 30
  stop_for_steps within 500 700
  wait "$launcher"; rc=$?
  exported within; erc=$?
  grep "are missing" "$tmp/launch_within.log" | cut -c1-200 | sed 's/^/  /'
  check "stopped for 200 states: the run ends as herd_sim's (rc $rc) and the recorder names no missing state" \
    '[ $rc -eq $sim_rc ] && ! grep -q "are missing" "$tmp/launch_within.log"'
  check "and the recording exports (rc $erc) to herd_sim's trajectory, byte for byte" \
    '[ $erc -eq 0 ] && cmp -s "$tmp/sim_within/trajectory.csv" "$tmp/exported_within/trajectory.csv"'

  # A recorder still busy when the run ends (one under ThreadSanitizer was seconds behind): its
  # stand-in records, then takes 7 s more, ignoring SIGTERM. herd_launch takes the binaries beside
  # itself, so a copy of it runs with the real ones and the stand-in.
  mkdir -p "$tmp/slow_bin"
  bin=$(cd "$BIN" && pwd)
  cp "$bin/herd_launch" "$tmp/slow_bin/"
  for b in herd_world herd_attacker herd_defender; do ln -s "$bin/$b" "$tmp/slow_bin/$b"; done
  printf '#!/usr/bin/env bash\ntrap "" TERM\n"%s" "$@"\nsleep 7\necho "the stand-in is done"\n' "$bin/herd_logger" > "$tmp/slow_bin/herd_logger"
  chmod +x "$tmp/slow_bin/herd_logger"
  sed "s/^duration: .*/duration: 5/" "$SRC/scenarios/paper.yaml" > "$tmp/at_end.yaml"
  setsid "$tmp/slow_bin/herd_launch" "$tmp/at_end.yaml" --domain 68 --out "$tmp/at_end" --record "$tmp/at_end.mcap" > "$tmp/launch_at_end.log" 2>&1 &
  launcher=$!; pids+=($launcher)
  wait "$launcher"
  exported at_end; erc=$?
  check "a recorder busy for 7 s after the run: herd_launch waits for it to finish" \
    'grep -q "^\[recorder\] the stand-in is done" "$tmp/launch_at_end.log" && ! grep -q "did not finish writing" "$tmp/launch_at_end.log"'
  check "and its file exports (rc $erc)" '[ $erc -eq 0 ]'

  stalled beyond 70
  stop_for_steps beyond 1000 5000
  wait "$launcher"; rc=$?
  exported beyond; erc=$?
  grep "are missing" "$tmp/launch_beyond.log" "$tmp/export_beyond.err" | cut -c1-200 | sed 's/^/  /'
  check "stopped for 4000 states: the recorder names the world states it lacks" \
    'grep -Eq "^\[recorder\] herd_logger: warning: world states [0-9]+-[0-9]+.* are missing from .*beyond.mcap \([0-9]+ of 7001\)" "$tmp/launch_beyond.log"'
  check "and export refuses the file (rc $erc), naming them" \
    '[ $erc -eq 2 ] && grep -Eq "beyond.mcap: world states [0-9]+-[0-9]+.* are missing from the recording \([0-9]+ of 7001\)" "$tmp/export_beyond.err"'
  ;;
kill9)
  need_reader
  start "$BIN/herd_logger" record -o "$tmp/cut.mcap" --domain 65
  recorder=${pids[0]}
  start "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain 65
  # Two whole chunks (one every 0.5 s) in the file, then the recorder dies mid-run. The count of
  # messages a size holds is not fixed (a scene is 30-50 KB, a command 55 bytes): wait for chunks.
  chunks_on_disk() { node "$READER" chunks "$tmp/cut.mcap" 2>/dev/null | node -e "try { console.log(JSON.parse(require('fs').readFileSync(0,'utf8')).chunks) } catch { console.log(0) }"; }
  two_chunks() { [ "$(chunks_on_disk)" -ge 2 ]; }
  require "the recording did not grow" wait_until 120 two_chunks
  kill -9 "$recorder"
  node "$READER" stream "$tmp/cut.mcap" > "$tmp/stream.json"; rc=$?
  check "a recorder killed with -9 leaves a file the streaming reader opens" '[ $rc -eq 0 ]'
  node "$READER" chunks "$tmp/cut.mcap" > "$tmp/chunks.json"
  messages=$(json "j.messages" < "$tmp/stream.json")
  in_chunks=$(json "j.messages" < "$tmp/chunks.json")
  check "with every message of its $(json "j.chunks" < "$tmp/chunks.json") whole chunks ($messages of $in_chunks)" '[ "$messages" -eq "$in_chunks" ] && [ "$messages" -gt 0 ]'
  check "and no summary (the stream did not end)" '[ "$(json "j.complete" < "$tmp/stream.json")" = false ]'
  "$BIN/herd_logger" info "$tmp/cut.mcap" > /dev/null 2> "$tmp/info.err"; rc=$?
  check "herd_logger says it is truncated, exit 2" '[ $rc -eq 2 ] && grep -q "truncated" "$tmp/info.err"'
  ;;
bad_input)
  echo "not: mcap" > "$tmp/text.mcap"
  "$BIN/herd_logger" export "$tmp/text.mcap" --out "$tmp/x" > /dev/null 2> "$tmp/err"; rc=$?
  check "a file that is not MCAP: exit 2 with a clear error" '[ $rc -eq 2 ] && grep -q "text.mcap: not an MCAP file" "$tmp/err"'
  "$BIN/herd_logger" play "$tmp/text.mcap" --domain 66 > /dev/null 2> "$tmp/err"; rc=$?
  check "play refuses it too" '[ $rc -eq 2 ] && grep -q "not an MCAP file" "$tmp/err"'
  printf '\x89MCAP0\r\n\x01\x10\x00\x00' > "$tmp/short.mcap"
  "$BIN/herd_logger" info "$tmp/short.mcap" > /dev/null 2> "$tmp/err"; rc=$?
  check "a truncated file: exit 2" '[ $rc -eq 2 ] && grep -q "truncated" "$tmp/err"'
  head -c 100000 /dev/urandom > "$tmp/random.mcap"
  "$BIN/herd_logger" export "$tmp/random.mcap" --out "$tmp/y" > /dev/null 2>&1; rc=$?
  check "random bytes: exit 2, no crash" '[ $rc -eq 2 ]'
  "$BIN/herd_logger" echo no_such_topic --domain 66 > /dev/null 2> "$tmp/err"; rc=$?
  check "an unknown topic: exit 2 naming the topics" '[ $rc -eq 2 ] && grep -q "unknown topic .no_such_topic.; the topics are scenario, world_state, command, diagnostics" "$tmp/err"'
  "$BIN/herd_logger" record -o "$tmp/z.mcap" --topics bogus --domain 66 > /dev/null 2>&1; rc=$?
  check "record with an unknown topic: exit 2" '[ $rc -eq 2 ]'
  "$BIN/herd_logger" export /nonexistent.mcap --out "$tmp/w" > /dev/null 2>&1; rc=$?
  check "a missing file: exit 2" '[ $rc -eq 2 ]'
  ;;
live_tools)
  # 120 s: the run outlasts every wait below (each has its deadline), whatever discovery takes.
  sed "s/^duration: .*/duration: 120/" "$SRC/scenarios/paper.yaml" > "$tmp/s.yaml"
  setsid "$BIN/herd_launch" "$tmp/s.yaml" --domain 67 --mode realtime --rate 100 --log-json "$tmp/events" > "$tmp/launch.log" 2>&1 &
  pids+=($!)
  require "the run did not start" wait_for_event "$tmp/events" all_joined "" 60
  timeout 20 "$BIN/herd_logger" echo world_state --domain 67 --count 3 > "$tmp/echo"
  check "echo prints one line per sample" '[ "$(grep -c "^step [0-9]* t " "$tmp/echo")" = 3 ]'
  timeout 20 "$BIN/herd_logger" echo command --domain 67 --id d2 --count 5 --json > "$tmp/echo.json"
  check "echo --json --id gives JSON lines of that agent only" '[ "$(node -e "const l=require(\"fs\").readFileSync(0,\"utf8\").trim().split(\"\\n\").map(JSON.parse); console.log(l.length===5 && l.every(x=>x.agent_id===\"d2\"))" < "$tmp/echo.json")" = true ]'
  timeout 20 "$BIN/herd_logger" echo diagnostics --domain 67 --every 10 --count 2 > "$tmp/diag"
  check "echo --every on diagnostics" '[ "$(grep -c " psi " "$tmp/diag")" = 2 ]'
  # hz prints a line a second from its start, whenever discovery brings it the run: it runs until
  # a line shows the world state and then one more (30 s at most); that next whole second is the
  # one checked. (Its value is not checked against 100 Hz: the first second with samples also
  # holds the world state's transient-local history, and a real-time world on two loaded cores
  # ticks late at times; both were seen here.)
  setsid "$BIN/herd_logger" hz --domain 67 --duration 60 > "$tmp/hz" &
  hz_pid=$!; pids+=($hz_pid)
  first_flowing() { awk '{ for (i = 1; i < NF; i++) if ($i == "herding/world_state" && $(i+1) + 0 > 0) { print NR; exit } }' "$tmp/hz"; }
  a_second_after() { local k; k=$(first_flowing); [ -n "$k" ] && [ "$(wc -l < "$tmp/hz")" -gt "$k" ]; }
  wait_until 30 a_second_after
  kill -INT "$hz_pid"; wait "$hz_pid"
  lines=$(grep -c "herding/scenario [0-9.]* Hz   herding/world_state [0-9.]* Hz   herding/command [0-9.]* Hz   herding/diagnostics [0-9.]* Hz" "$tmp/hz")
  k=$(first_flowing)
  rate=$([ -n "$k" ] && sed -n "$((k + 1))p" "$tmp/hz" | grep -o "herding/world_state [0-9.]* Hz" | awk '{print $2}')
  check "hz prints a line a second with every topic ($lines lines)" '[ "$lines" -ge 2 ]'
  check "hz sees the world state flowing (the second after its first samples, line $((${k:-0} + 1)): ${rate:-no} Hz)" \
    'awk -v r="${rate:-0}" "BEGIN{exit !(r>5 && r<300)}"'
  # list prints what it discovered in a fixed window: windows of 2, 4, 8.. s until it shows the
  # world, the agents alive and the topics (30 s at most).
  listed='grep -q "herd_world" "$tmp/list" && grep -q "d3  defender  alive" "$tmp/list" && grep -q "attacker  attacker  alive" "$tmp/list"'
  until_seen "$tmp/list" 2 30 "$listed"' && grep -q "herding/command \[herding::msg::Command\]" "$tmp/list"' \
    timeout 60 "$BIN/herd_logger" list --domain 67 --duration @W@
  check "list shows the world and the agents, alive (a ${window} s window)" "$listed"
  check "list shows the topics" 'grep -q "herding/command \[herding::msg::Command\]" "$tmp/list"'
  [ $fails -eq 0 ] || { cat "$tmp/echo.json"; cat "$tmp/list"; }
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
finish
