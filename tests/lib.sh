# Shared by the multi-process test scripts: result counting and process cleanup.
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
