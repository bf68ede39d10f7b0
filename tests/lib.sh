# Shared by the multi-process test scripts: result counting, process cleanup, waiting, JSON fields.
# Source it after setting case_name; it makes $tmp and kills every started process on exit.
tmp=$(mktemp -d)
pids=()
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
source "$(dirname "${BASH_SOURCE[0]}")/events.sh"
cleanup() {
  # Each started process leads its own process group: stop the whole group, children included.
  for p in "${pids[@]}"; do kill -TERM -- "-$p" 2>/dev/null; kill -TERM "$p" 2>/dev/null; done
  for _ in $(seq 20); do
    alive=0; for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break; sleep 0.15
  done
  for p in "${pids[@]}"; do kill -KILL -- "-$p" 2>/dev/null; kill -KILL "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
start() { setsid "$@" & pids+=($!); }   # a background process (group) that cleanup() will kill
json() { node -e "const j=JSON.parse(require('fs').readFileSync(0,'utf8')); console.log($1)"; }  # EXPR of the JSON j on stdin

# Hang guards (a run's `timeout`, the wait for a premise) are sized for a release build. A slower
# build (ThreadSanitizer: 5-15x) sets HERDING_TEST_SLOWDOWN, a whole factor, to stretch them.
# Bounds that a check asserts (a rejoin within 3 s) are the behaviour under test: never stretched.
slowdown=${HERDING_TEST_SLOWDOWN:-1}
[[ "$slowdown" =~ ^[1-9][0-9]*$ ]] || { echo "HERDING_TEST_SLOWDOWN must be a whole number >= 1, not '$slowdown'" >&2; exit 2; }
deadline() { echo $(( $1 * slowdown )); }  # SECONDS: a hang guard, stretched for a slow build

# Waiting for what a test needs, with a deadline, instead of sleeping.
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
wait_for_line() {  # FILE PATTERN TIMEOUT_S: prints the ms waited, or -1 (and fails) at the deadline
  local t0; t0=$(now_ms)
  while ! grep -q -- "$2" "$1" 2>/dev/null; do
    [ $(( $(now_ms) - t0 )) -gt $(( $3 * 1000 )) ] && { echo -1; return 1; }
    sleep 0.02
  done
  echo $(( $(now_ms) - t0 ))
}
wait_for_event() {  # FILE EVENT AGENT TIMEOUT_S [PROCESS]: prints the ms waited, or -1 (and fails)
  wait_for_line "$1" "$(event_pattern "$2" "$3" "${5:-}")" "$4"
}
wait_for_lines() {  # FILE PATTERN COUNT TIMEOUT_S: until COUNT lines match
  local t0; t0=$(now_ms)
  while [ "$(grep -c -- "$2" "$1" 2>/dev/null)" -lt "$3" ]; do
    [ $(( $(now_ms) - t0 )) -gt $(( $4 * 1000 )) ] && return 1
    sleep 0.02
  done
}
wait_for_size() {  # FILE BYTES TIMEOUT_S: until the file holds at least BYTES
  local t0; t0=$(now_ms)
  while [ "$(stat -c %s "$1" 2>/dev/null || echo 0)" -lt "$2" ]; do
    [ $(( $(now_ms) - t0 )) -gt $(( $3 * 1000 )) ] && return 1
    sleep 0.02
  done
}
# A run under way: its trajectory.csv (flushed in 64 KiB blocks, about 300 lockstep steps of the
# paper scenario) has reached the disk. DIR TIMEOUT_S
wait_for_steps() { wait_for_size "$1/trajectory.csv" 1 "$2"; }
# Polls COMMAND... (every 0.1 s) until it succeeds or TIMEOUT_S have passed. TIMEOUT_S COMMAND...
wait_until() {
  local t0 limit="$1"; shift
  t0=$(now_ms)
  until "$@"; do
    [ $(( $(now_ms) - t0 )) -gt $(( limit * 1000 )) ] && return 1
    sleep 0.1
  done
}
# A tool that only looks for a fixed window (herd_logger list): runs COMMAND... with stdout and
# stderr to FILE, every argument's @W@ replaced by the window, of FIRST_S s, then twice as long
# each time (the last cut to what is left), until CONDITION (evaluated, as check's) holds or
# TIMEOUT_S have passed. $window is the last try's. FILE FIRST_S TIMEOUT_S CONDITION COMMAND...
until_seen() {
  local file="$1" w="$2" limit="$3" condition="$4" t0 left a args; shift 4
  t0=$(now_ms)
  while :; do
    args=(); for a in "$@"; do args+=("${a//@W@/$w}"); done
    "${args[@]}" > "$file" 2>&1
    window=$w
    eval "$condition" && return 0
    left=$(( limit * 1000 - ($(now_ms) - t0) ))
    [ $left -gt 100 ] || return 1
    w=$(awk -v w="$w" -v l="$left" 'BEGIN { w *= 2; if (w * 1000 > l) w = l / 1000; printf "%g", w }')
  done
}
# A test's premise, which a check's meaning rests on (the run started, a client subscribed):
# DESCRIPTION COMMAND... runs COMMAND (its stdout discarded: a premise is a yes or a no) and, if it
# fails, ends the case there as failed, saying so, with the closing line (the EXIT trap stops what
# it started). --show FILE first: then also FILE's last lines. Not in a subshell: exit ends it only.
require() {
  local show=""
  [ "$1" = --show ] && { show="$2"; shift 2; }
  local what="$1"; shift
  "$@" > /dev/null && return 0
  [ -z "$show" ] || { echo "  the end of $show:"; tail -n 15 "$show" 2> /dev/null | sed 's/^/    /'; }
  echo "FAIL: $what (precondition: the test's premise did not happen)"
  fails=$((fails+1))
  finish
}
