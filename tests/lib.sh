# Shared by the multi-process test scripts: result counting, process cleanup, waiting, JSON fields.
# Source it after setting case_name; it makes $tmp and kills every started process on exit.
tmp=$(mktemp -d)
pids=()
fails=0; passes=0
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
check() { if eval "$2"; then passes=$((passes+1)); else echo "FAIL: $1"; fails=$((fails+1)); fi; }
finish() { echo "$case_name: $passes passed, $fails failed"; [ $fails -eq 0 ]; exit $?; }
start() { setsid "$@" & pids+=($!); }   # a background process (group) that cleanup() will kill
json() { node -e "const j=JSON.parse(require('fs').readFileSync(0,'utf8')); console.log($1)"; }  # EXPR of the JSON j on stdin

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
