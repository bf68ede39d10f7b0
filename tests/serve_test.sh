#!/usr/bin/env bash
# herd_logger serve end to end: a Foxglove WebSocket client (@foxglove/ws-protocol, decoding with
# @foxglove/omgidl-serialization), slow, vanished and rate-limited (--max-rate) clients, malformed client messages, and the
# viewer page in headless Chromium. Usage: serve_test.sh CASE BUILD_DIR SOURCE_DIR. Each case has
# its own DDS domain (200-209) and TCP port; every process a case starts is killed when it ends.
# `secured` watches a secured run with the logger identity, which renews its participant when a
# handshake is stuck (Fast DDS 2.9, docs/security.md).
set -u
case_name="$1"; BUILD="$2"; SRC="$3"
BIN="$BUILD/bin"
CLIENTS="$SRC/tests/serve_client"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
if [ ! -d "$CLIENTS/node_modules/@foxglove/ws-protocol" ] || [ ! -d "$CLIENTS/node_modules/playwright-core" ]; then
  echo "FAIL: the npm packages of tests/serve_client are not installed (tools/test.sh installs them)"; exit 1
fi
client() { node "$CLIENTS/client.mjs" "$@"; }
start_logged() { local log="$1"; shift; setsid "$@" > "$log" 2>&1 & pids+=($!); }  # like start, output to LOG
watcher() {  # NAME [OPTIONS]: a Foxglove client in the background (tmp/NAME.json at its end), subscribed when this returns
  local name="$1"; shift
  start_logged "$tmp/$name.log" node "$CLIENTS/client.mjs" watch "ws://127.0.0.1:$port/" "$tmp/$name.json" "$@"
  require --show "$tmp/$name.log" "client $name did not subscribe" wait_for_line "$tmp/$name.log" subscribed 30
}
serve() {  # DOMAIN PORT [OPTIONS]: a server in the background, ready when this returns
  port="$2"
  setsid "$BIN/herd_logger" serve --domain "$1" --port "$2" "${@:3}" > "$tmp/serve.out" 2> "$tmp/serve.err" & pids+=($!)
  serve_pid=${pids[-1]}
  require --show "$tmp/serve.err" "serve did not start" wait_for_line "$tmp/serve.err" "serving on" 20
}
stop_serve() {  # its last lines: the counts and the DDS latency
  kill -INT "$serve_pid" 2>/dev/null
  for _ in $(seq 100); do kill -0 "$serve_pid" 2>/dev/null || break; sleep 0.05; done
  sed 's/^/  serve: /' "$tmp/serve.out"
}
launch() {  # DOMAIN OUT_DIR [SCENARIO]: the paper run (or SCENARIO), in the foreground
  timeout 150 "$BIN/herd_launch" "${3:-$SRC/scenarios/paper.yaml}" --domain "$1" --out "$2" > "$tmp/launch.log" 2>&1
}
topics_ok() {  # OUT.json of a watch client: the four herding channels (cdr, omgidl) and the scene
  [ "$(json "j.channels.filter(c=>c.topic.startsWith('herding/')&&c.encoding==='cdr'&&c.schemaEncoding==='omgidl'&&c.schemaName.startsWith('herding::msg::')).length" < "$1")" = 4 ] &&
  [ "$(json "j.channels.filter(c=>c.topic==='/scene'&&c.encoding==='json'&&c.schemaEncoding==='jsonschema'&&c.schemaName==='foxglove.SceneUpdate').length" < "$1")" = 1 ]
}
wait_file() { wait_for_size "$1" 1 "$2"; }
watched_run() {  # DOMAIN: the paper run in tmp/dist, watched by client c; its check in tmp/check.json
  launch "$1" "$tmp/dist"; rc=$?
  check "the run exits 0" '[ $rc -eq 0 ]'
  grep -o "[0-9.]* steps/s" "$tmp/launch.log" | sed 's/^/  run: /'
  require --show "$tmp/c.log" "no result from the client" wait_file "$tmp/c.json" 60
  client check "$tmp/c.json" "$tmp/dist/trajectory.csv" > "$tmp/check.json"; cat "$tmp/check.json"
}

case "$case_name" in
foxglove_client)
  serve 200 18765
  watcher c --all
  watched_run 200
  check "the client lists the four herding channels (cdr, omgidl) and the scene (json, jsonschema)" 'topics_ok "$tmp/c.json"'
  check "the serverInfo names herd_logger" '[ "$(json "j.serverInfo.name" < "$tmp/c.json")" = herd_logger ]'
  check "it decoded 1000 world states at least" '[ "$(json "j.states" < "$tmp/check.json")" -ge 1000 ]'
  check "every decoded position and velocity equals trajectory.csv's row" '[ "$(json "j.mismatched" < "$tmp/check.json")" = 0 ] && [ "$(json "j.compared" < "$tmp/check.json")" -gt 0 ]'
  check "the last state it got is the end of the run" '[ "$(json "j.last_phase" < "$tmp/check.json")" = PHASE_FINISHED ]'
  check "scene messages came too (JSON)" '[ "$(json "j.scenes" < "$tmp/check.json")" -gt 0 ]'
  check "and the commands of every agent and the diagnostics of every defender, decoded" \
    '[ "$(json "[\"attacker\",\"d1\",\"d2\",\"d3\"].filter(a=>j.others[\"herding/command \"+a]>100).length" < "$tmp/check.json")" = 4 ] &&
     [ "$(json "[\"d1\",\"d2\",\"d3\"].filter(a=>j.others[\"herding/diagnostics \"+a]>100).length" < "$tmp/check.json")" = 3 ]'
  stop_serve
  ;;
slow_clients)
  # The paused client resumes after the run and within the 60 s after which serve closes a client
  # that answers no ping: a short run (4,000 steps), and a resume after 50 s at the latest for a
  # loaded machine's slower run (docs/reliability.md).
  sed "s/^duration: .*/duration: 40/" "$SRC/scenarios/paper.yaml" > "$tmp/s.yaml"
  "$BIN/herd_sim" "$tmp/s.yaml" --out "$tmp/sim" > /dev/null
  serve 201 18766
  watcher paused --pause-after 50 --resume-file "$tmp/resume" --max-pause 50 --deadline 200
  watcher killed --kill-after 300
  killed_pid=${pids[-1]}
  watcher normal
  launch 201 "$tmp/dist" "$tmp/s.yaml"; rc=$?
  check "the run goes to its end (exit 1: 40 s is too short to herd)" '[ $rc -eq 1 ] && grep -q "\"steps\": 4000" "$tmp/dist/summary.json"'
  grep -o "[0-9.]* steps/s" "$tmp/launch.log" | sed 's/^/  run: /'
  check "its trajectory equals herd_sim's byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
  check "the killed client is gone (SIGKILL after 300 states)" 'st=$(ps -o stat= -p $killed_pid); { [ -z "$st" ] || [[ "$st" == Z* ]]; } && [ ! -f "$tmp/killed.json" ]'
  require --show "$tmp/normal.log" "no result from the normal client" wait_file "$tmp/normal.json" 60
  client check "$tmp/normal.json" "$tmp/dist/trajectory.csv" > "$tmp/normal.check"; cat "$tmp/normal.check"
  # A normal rate: the other client got states all along the run (no stall beside the paused one).
  gap=$(node -e "const j=JSON.parse(require('fs').readFileSync('$tmp/normal.json','utf8'));let g=0;for(let i=1;i<j.states.length;i++)g=Math.max(g,j.states[i].client_ns-j.states[i-1].client_ns);console.log((g/1e6).toFixed(1))")
  echo "  the normal client's largest gap between two states: $gap ms"
  check "the normal client got 1000 states at least, all equal to trajectory.csv, up to the end" \
    '[ "$(json "j.states" < "$tmp/normal.check")" -ge 1000 ] && [ "$(json "j.mismatched" < "$tmp/normal.check")" = 0 ] && [ "$(json "j.last_phase" < "$tmp/normal.check")" = PHASE_FINISHED ]'
  check "and never waited 2 s for one" 'awk "BEGIN{exit !($gap < 2000)}"'
  # The paused client: resumed after the run, it gets the newest states and the end, not the backlog.
  touch "$tmp/resume"
  require --show "$tmp/paused.log" "no result from the paused client, resumed" wait_file "$tmp/paused.json" 60
  client check "$tmp/paused.json" "$tmp/dist/trajectory.csv" > "$tmp/paused.check"; cat "$tmp/paused.check"
  check "the paused client, resumed, gets to the end of the run" '[ "$(json "j.last_phase" < "$tmp/paused.check")" = PHASE_FINISHED ] && [ "$(json "j.mismatched" < "$tmp/paused.check")" = 0 ]'
  check "with far fewer states than the normal one, at most half (the rest was dropped)" \
    '[ $(( 2 * $(json "j.states" < "$tmp/paused.check") )) -le "$(json "j.states" < "$tmp/normal.check")" ]'
  check "the server still answers" '[ "$(curl -s -o /dev/null -w "%{http_code}" http://127.0.0.1:18766/)" = 200 ]'
  stop_serve
  check "it counted messages dropped for the slow client" 'grep -Eq " [1-9][0-9]* dropped for slow clients" "$tmp/serve.out"'
  ;;
max_rate)
  # --max-rate 20: each channel at most 20 messages a second to each client, the newest, so a
  # viewer of a lockstep run (thousands of states a second) gets its display rate and the end.
  serve 206 18770 --max-rate 20
  watcher c --all
  watched_run 206
  n=$(json "j.states.length" < "$tmp/c.json")
  span=$(json "(j.states[j.states.length-1].client_ns-j.states[0].client_ns)/1e9" < "$tmp/c.json")
  echo "  $n world states in ${span} s"
  check "world states: 20 a second at most ($n in ${span} s), more than one" \
    'awk -v n="$n" -v t="$span" "BEGIN{exit !(n >= 2 && n <= 20 * t + 2)}"'
  check "each the run's own (equal to trajectory.csv), the last the end of the run" \
    '[ "$(json "j.mismatched" < "$tmp/check.json")" = 0 ] && [ "$(json "j.last_phase" < "$tmp/check.json")" = PHASE_FINISHED ]'
  # One channel holds every agent's commands: each agent's newest goes at each turn, so each gets
  # about as many as the world states (one agent's newest for all would give each about a quarter).
  most=$(json "Math.max(...Object.entries(j.others).filter(([k])=>k.startsWith('herding/command ')).map(([,n])=>n))" < "$tmp/c.json")
  least=$(json "Math.min(...Object.entries(j.others).filter(([k])=>k.startsWith('herding/command ')).map(([,n])=>n))" < "$tmp/c.json")
  check "every agent's commands: each at most 20 a second ($most), each about as many as the states ($least)" \
    '[ "$(json "Object.keys(j.others).filter(k=>k.startsWith(\"herding/command \")).length" < "$tmp/c.json")" = 4 ] &&
     awk -v m="$most" -v l="$least" -v n="$n" -v t="$span" "BEGIN{exit !(m <= 20 * (t + 2) + 2 && 2 * l >= n)}"'
  stop_serve
  check "serve counted what it left out" 'grep -Eq " [1-9][0-9]* left out by --max-rate" "$tmp/serve.out"'
  ;;
malformed)
  serve 202 18767
  "$BIN/herd_logger" serve --domain 202 --port 18767 > /dev/null 2> "$tmp/second.err"; rc=$?
  check "a second server on the same port exits 2, saying why" '[ $rc -eq 2 ] && grep -q "cannot listen on 0.0.0.0:18767" "$tmp/second.err"'
  start_logged "$tmp/bad.log" node "$CLIENTS/client.mjs" malformed ws://127.0.0.1:18767/ "$tmp/bad.json" --deadline 120
  bad_pid=${pids[-1]}
  require --show "$tmp/bad.log" "the malformed client did not subscribe" wait_for_line "$tmp/bad.log" subscribed 30
  # Not HTTP at all, and a request cut short: the connection closes, the server goes on.
  exec 3<> /dev/tcp/127.0.0.1/18767; printf 'NOT HTTP AT ALL\r\n\r\n' >&3; exec 3>&-
  exec 3<> /dev/tcp/127.0.0.1/18767; printf 'GET / HT' >&3; exec 3>&-
  check "GET /missing is a 404" '[ "$(curl -s -o /dev/null -w "%{http_code}" http://127.0.0.1:18767/missing)" = 404 ]'
  check "POST / is a 405" '[ "$(curl -s -o /dev/null -w "%{http_code}" -X POST -d x http://127.0.0.1:18767/)" = 405 ]'
  launch 202 "$tmp/dist"; rc=$?
  check "the run exits 0" '[ $rc -eq 0 ]'
  kill -TERM "$bad_pid"
  require --show "$tmp/bad.log" "no result from the malformed client" wait_file "$tmp/bad.json" 10
  cat "$tmp/bad.json" | head -c 3000; echo
  check "the subprotocol is foxglove.websocket.v1" '[ "$(json "j.protocol" < "$tmp/bad.json")" = foxglove.websocket.v1 ]'
  check "each of the 14 bad messages got a status message (warning or error)" \
    '[ "$(json "j.statuses.filter(s=>s.level>=1&&typeof s.message===\"string\").length" < "$tmp/bad.json")" = 14 ]'
  check "and the same connection then got its subscribed states" '[ "$(json "j.binary" < "$tmp/bad.json")" -gt 0 ]'
  check "the page is still served" '[ "$(curl -s -o /dev/null -w "%{http_code}" http://127.0.0.1:18767/)" = 200 ]'
  check "the server is still there" 'kill -0 $serve_pid'
  stop_serve
  ;;
browser)
  # The viewer page as a person sees it (tests/serve_client/page.mjs): two window sizes, a run's end,
  # a second run on the same server, the server gone and back. Screenshots stay in the build folder.
  [ -x /usr/bin/chromium ] || { echo "FAIL: /usr/bin/chromium is missing (tools/setup.sh installs it)"; exit 1; }
  shots="$BUILD/test_artifacts/viewer"
  rm -rf "$shots"; mkdir -p "$shots"
  serve 203 18768
  start_logged "$tmp/page.log" node "$CLIENTS/page.mjs" watch http://127.0.0.1:18768/ "$shots" --deadline 400
  require --show "$tmp/page.log" "headless Chromium did not open the pages, or they did not connect" \
    wait_for_line "$tmp/page.log" "pages connected" 120
  timeout 200 "$BIN/herd_launch" "$SRC/scenarios/two_attackers_obstacles.yaml" --domain 203 --out "$tmp/run1" > "$tmp/launch.log" 2>&1; rc=$?
  check "run 1 (two attackers, obstacles) exits 0" '[ $rc -eq 0 ]'
  require --show "$tmp/page.log" "the pages did not show the end of run 1" wait_for_line "$tmp/page.log" "run 1 seen" 60
  launch 203 "$tmp/run2"; rc=$?
  check "run 2 (the paper's) exits 0" '[ $rc -eq 0 ]'
  require --show "$tmp/page.log" "the pages did not show the end of run 2" wait_for_line "$tmp/page.log" "run 2 seen" 60
  stop_serve
  require --show "$tmp/page.log" "the page did not say that the connection was lost" wait_for_line "$tmp/page.log" "page lost" 30
  serve 203 18768
  require --show "$tmp/page.log" "the page did not connect again by itself" wait_for_line "$tmp/page.log" "page back" 30
  require --show "$tmp/page.log" "no result from the pages" wait_file "$shots/page.json" 30
  node "$CLIENTS/page.mjs" check "$shots/page.json" "$tmp/run1" "$tmp/run2" > "$tmp/page.check"; cat "$tmp/page.check"
  pc() { json "j.$1" < "$tmp/page.check"; }
  check "no script error on the page" '[ "$(pc page_errors.length)" = 0 ]'
  check "every agent drawn is where trajectory.csv has it, at the page's transform ($(pc compared) compared)" \
    '[ "$(pc mismatched)" = 0 ] && [ "$(pc compared)" -gt 0 ] && [ "$(pc placedWrong)" = 0 ]'
  check "every agent inside the canvas, in its colour there ($(pc pixels) pixels)" \
    '[ "$(pc outside)" = 0 ] && [ "$(pc pixelsWrong)" = 0 ] && [ "$(pc pixels)" -gt 0 ]'
  check "one label per agent, in its colour, seen on the canvas; no second text of an agent's id ($(pc labelSnapshots) snapshots)" \
    '[ "$(pc labelsWrong)" = 0 ] && [ "$(pc labelsUnseen)" = 0 ] && [ "$(pc sceneTextsOfAgents)" = 0 ] && [ "$(pc labelSnapshots)" -gt 0 ]'
  check "each team in one colour of its own (summary.json's teams), attackers apart, spares grey, the legend lists them" \
    '[ "$(pc teamChecks)" -ge 4 ] && [ "$(pc teamWrong)" = 0 ] && [ "$(pc legendWrong)" = 0 ]'
  check "no horizontal overflow, no cut cell, numbers rounded (positions to 0.01 m)" \
    '[ "$(pc overflow)" = 0 ] && [ "$(pc cellsCut)" = 0 ] && [ "$(pc longNumbers)" = 0 ] && [ "$(pc positionsUnrounded)" = 0 ]'
  check "the view fits P, S, the obstacles and every start, and holds still over a run (it never grew)" \
    '[ "$(pc fitChecks)" -ge 5 ] && [ "$(pc fitWrong)" = 0 ] && [ "$(pc moved)" = 0 ] && [ "$(pc grew)" = 0 ]'
  check "resized to 1000x700, it redraws the same box at the new size" \
    '[ "$(pc resized.sameBox)" = true ] && [ "$(pc resized.width)" != "$(pc "resized.before[0]")" ]'
  check "a new run on the same server: a new run id, its own box, its end said (success)" \
    '[ "$(pc run2Reset.newRun)" = true ] && [ "$(pc run2Reset.newBox)" = true ] && [ "$(pc run2Reset.outcome)" = 0 ] && [ "$(pc banners.run2_end)" = finished ]'
  check "the server gone, the page says so" '[ "$(pc banners.lost_end)" = lost ]'
  echo "  screenshots: $(cd "$shots" && ls *.png | tr '\n' ' ')"
  stop_serve
  ;;
secured)
  # A secured run watched live: serve with the logger identity decrypts the run, and every agent
  # comes by id (the ids travel inside the protected data, not in the clear).
  require "make-keys.sh did not make the keystore" "$SRC/tools/security/make-keys.sh" "$tmp/keys" --attacker-ids north,east --defenders 6
  serve 204 18769 --security "$tmp/keys"
  # The client's deadline outlasts the launch's (its default, 120 s, ended it before the run did
  # at 117 steps/s on two loaded cores).
  watcher c --all --deadline 300
  # The whole run (15,000 steps, a minute here): serve renews its participant 10 s after a stuck
  # handshake, and the run must outlast that (a 40 s run ended in the middle of a renewal).
  # 175-230 steps/s here (eleven secured participants and a Node client on two cores): room for 100.
  timeout 240 "$BIN/herd_launch" "$SRC/scenarios/two_attackers_obstacles.yaml" --domain 204 --out "$tmp/dist" \
    --security "$tmp/keys" > "$tmp/launch.log" 2>&1; rc=$?
  "$BIN/herd_sim" "$SRC/scenarios/two_attackers_obstacles.yaml" --out "$tmp/sim" > /dev/null
  check "the secured two-attacker run succeeds and is herd_sim's, byte for byte (rc $rc)" '[ $rc -eq 0 ] && cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
  grep -o "[0-9.]* steps/s" "$tmp/launch.log" | sed 's/^/  run: /'
  require --show "$tmp/c.log" "no result from the client" wait_file "$tmp/c.json" 60
  client check "$tmp/c.json" "$tmp/dist/trajectory.csv" > "$tmp/check.json"; cat "$tmp/check.json"
  check "the client lists the four herding channels and the scene" 'topics_ok "$tmp/c.json"'
  check "it decoded 1000 world states at least, each equal to trajectory.csv's row" \
    '[ "$(json "j.states" < "$tmp/check.json")" -ge 1000 ] && [ "$(json "j.mismatched" < "$tmp/check.json")" = 0 ] && [ "$(json "j.compared" < "$tmp/check.json")" -gt 0 ]'
  check "the last state it got is the end of the run" '[ "$(json "j.last_phase" < "$tmp/check.json")" = PHASE_FINISHED ]'
  grep "renewing" "$tmp/serve.err" | sed 's/^/  /'
  check "the commands of north, east and d1..d6 came, by id" \
    '[ "$(json "[\"north\",\"east\",\"d1\",\"d2\",\"d3\",\"d4\",\"d5\",\"d6\"].filter(a=>j.others[\"herding/command \"+a]>100).length" < "$tmp/check.json")" = 8 ]'
  stop_serve
  ;;
*)
  echo "unknown case $case_name"; exit 2 ;;
esac
finish
