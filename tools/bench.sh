#!/usr/bin/env bash
# The performance table of docs/performance.md, measured in one run on this machine:
#   embedded steps/s (bench_core) on the paper scenario and the scale scenario at N = 10, 30, 100;
#   distributed lockstep steps/s and step latency beside the bare DDS floor of the same run (one
#   state out, one reply per agent), discovery time, peak memory and CPU per process (bench_dds);
#   real time at 100 Hz with 3, 30 and 100 defenders: period jitter and the fraction of late
#   commands; what each option (standby, serve, security) adds to the CPU per step. Every figure
#   is printed beside its goal (issue 25, docs/performance.md).
# Usage: tools/bench.sh [--max-n N] [--seconds S] [--security DIR] [--reliability R]
#   --max-n N     largest defender count of the distributed rows (default 100: all four rows;
#                 30 saves about a minute; each row stops after 15 min)
#   --seconds S   simulated seconds of each distributed scale run (default 2, i.e. 200 steps)
#   --security D  also secure the distributed rows with this keystore (make-keys.sh --defenders >= N)
#   --reliability R  the per-step readers' reliability of the distributed rows: best-effort (default,
#                 as herd_launch) or reliable
# Builds first if needed (tools/setup.sh). Takes a few minutes at N = 100.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
max_n=100; seconds=2; security=(); reliability=best-effort
while [ $# -gt 0 ]; do
  case "$1" in
    --max-n) max_n="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --security) security=(--security "$2"); shift 2 ;;
    --reliability) reliability="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
source "$root/tools/setup.sh"
[ -x "$HERDING_BUILD/bin/bench_dds" ] || { herding_install_packages; herding_build; }
bin="$HERDING_BUILD/bin"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

echo "# herding defense benchmarks, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo)"
echo
echo "## embedded (bench_core: best of 5 whole runs)"
printf "| %-22s | %7s | %12s | %8s | %14s | %10s |\n" scenario steps "steps/s" "us/step" "us/defender" goal
printf "|%s|%s|%s|%s|%s|%s|\n" "------------------------" "---------" "--------------" "----------" "----------------" "------------"
fit_points=()
embedded_row() {  # label, scenario file, N, goal (steps/s)
  local out; out=$("$bin/bench_core" "$2" 2> /dev/null)
  local steps; steps=$(echo "$out" | sed -n 's/.*: \([0-9]*\) steps,.*/\1/p')
  local rate; rate=$(echo "$out" | sed -n 's/.*best \([0-9]*\),.*/\1/p')
  local us; us=$(awk -v r="$rate" 'BEGIN {printf "%.2f", 1e6 / r}')
  local per; per=$(awk -v u="$us" -v n="$3" 'BEGIN {printf "%.3f", u / n}')
  printf "| %-22s | %7s | %12s | %8s | %14s | %10s |\n" "$1" "$steps" "$rate" "$us" "$per" "${4:--}"
  fit_points+=("$3 $us")
}
embedded_row "paper (N=3)" "$root/scenarios/paper.yaml" 3 ">= 1.5M"
fit_points=()  # the fit is over the scale family only
for n in 10 20 30 50 100; do
  "$bin/make_scale_scenario" "$n" --out "$tmp/scale$n.yaml"
  embedded_row "scale N=$n" "$tmp/scale$n.yaml" "$n" "$([ "$n" -eq 100 ] && echo ">= 60k" || echo -)"
done
# Least squares of us/step = a + b N over the scale rows, and how far the largest row is off it.
printf "%s\n" "${fit_points[@]}" | awk '
  {n[NR] = $1; t[NR] = $2; sx += $1; sy += $2; sxx += $1 * $1; sxy += $1 * $2}
  END {
    m = NR; b = (m * sxy - sx * sy) / (m * sxx - sx * sx); a = (sy - b * sx) / m
    for (i = 1; i <= m; ++i) { f = a + b * n[i]; ss += (t[i] - f) ^ 2; st += (t[i] - sy / m) ^ 2 }
    printf "\nlinear fit over the scale rows: us/step = %.2f + %.3f N (R^2 = %.4f); at N = %d the fit gives %.1f us, measured %.1f us\n",
           a, b, 1 - ss / st, n[m], a + b * n[m], t[m]
  }'
echo
echo "## distributed lockstep (bench_dds; ${seconds} s of each scale scenario, the whole paper run; $reliability readers)"
printf "| %-4s | %9s | %9s | %9s | %11s | %8s | %9s | %9s | %9s | %9s | %-24s |\n" \
  N "floor/s" "floor med" "steps/s" "step med/p99" "vs floor" "discovery" "world MB" "agent MB" "agent CPU" goal
printf "|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|\n" ------ ----------- ----------- ----------- ------------- ---------- ----------- ----------- ----------- ----------- --------------------------
domain=180
for n in 3 10 30 100; do
  [ "$n" -le "$max_n" ] || continue
  if [ "$n" -eq 3 ]; then
    scenario="$root/scenarios/paper.yaml"
  else
    sed "s/^duration: .*/duration: $seconds/" "$tmp/scale$n.yaml" > "$tmp/run$n.yaml"
    scenario="$tmp/run$n.yaml"
  fi
  iterations=$(( n >= 30 ? 300 : 2000 ))
  if ! out=$(timeout 900 "$bin/bench_dds" "$scenario" --domain "$domain" --iterations "$iterations" "${security[@]}" \
         --reliability "$reliability" 2>&1); then
    printf "| %-4s | failed: %s |\n" "$n" "$(echo "$out" | tail -1)"
    pkill -f "bench_dds --echo .* --domain $domain( |\$)" 2> /dev/null || true  # its orphaned echoes
    domain=$((domain + 2)); continue
  fi
  domain=$((domain + 2))
  floor=$(echo "$out" | awk '/bare DDS floor/ {print $(NF-2), $(NF-1)}')
  run=$(echo "$out" | awk '/distributed lockstep step/ {print $(NF-2), $(NF-1), $NF}')
  ratio=$(echo "$out" | sed -n 's/.*(median): \([0-9.]*x\).*/\1/p')
  disc=$(echo "$out" | sed -n 's/.*joined \([0-9.]*\) s.*/\1 s/p')
  mem=$(echo "$out" | sed -n 's/memory: world \([0-9.]*\) MB, largest agent \([0-9.]*\) MB.*agents \([0-9.]*\) s each.*/\1 \2 \3/p')
  read -r floor_rate floor_med <<< "$floor"
  read -r rate med p99 <<< "$run"
  read -r world_mb agent_mb agent_cpu <<< "${mem:-- - -}"
  goal="<= 1.0x"; [ "$n" -eq 100 ] && goal="<= 1.0x, >= 300 steps/s"
  printf "| %-4s | %9s | %7s us | %9s | %5s/%5s us | %8s | %9s | %9s | %9s | %7s s | %-24s |\n" \
    "$n" "$floor_rate" "$floor_med" "$rate" "$med" "$p99" "$ratio" "${disc:--}" "$world_mb" "$agent_mb" "$agent_cpu" "$goal"
done
echo
echo "## real time at 100 Hz (herd_launch --mode realtime, 10 s = 1,000 periods; the world at nice -10 where allowed)"
printf "| %-4s | %9s | %14s | %14s | %10s | %-22s |\n" N "steps/s" "jitter median" "jitter p99" "late" goal
printf "|%s|%s|%s|%s|%s|%s|\n" ------ ----------- ---------------- ---------------- ------------ ------------------------
for n in 3 30 100; do
  [ "$n" -le "$max_n" ] || continue
  if [ "$n" -eq 3 ]; then src="$root/scenarios/paper.yaml"; else src="$tmp/scale$n.yaml"; fi
  sed "s/^duration: .*/duration: 10/" "$src" > "$tmp/rt$n.yaml"
  out=$("$bin/herd_launch" "$tmp/rt$n.yaml" --mode realtime --rate 100 --domain "$domain" "${security[@]}" \
        --reliability "$reliability" 2>&1 || true)
  domain=$((domain + 1))
  line=$(echo "$out" | grep "period jitter" | tail -1)
  rate=$(echo "$line" | sed -n 's/.*(\([0-9.]*\) steps\/s).*/\1/p')
  med=$(echo "$line" | sed -n 's/.*jitter median \([0-9.e+]*\) us.*/\1/p')
  p99=$(echo "$line" | sed -n 's/.*jitter median [0-9.e+]* us, p99 \([0-9.e+]*\) us.*/\1/p')
  late=$(echo "$line" | sed -n 's/.*(\([0-9.e+-]*\)% late).*/\1/p')
  case "$n" in 3) goal="0% late, p99 <= 1 ms" ;; 30) goal="0% late, p99 <= 0.5 ms" ;; *) goal="< 0.1% late, p99 <= 1 ms" ;; esac
  printf "| %-4s | %9s | %11s us | %11s us | %9s%% | %-22s |\n" "$n" "${rate:--}" "${med:--}" "${p99:--}" "${late:--}" "$goal"
done
echo
echo "floor: one world state of the scenario's size out, one command back from each of N+1 echo"
echo "processes, same types, QoS and transports; discovery: world start to the last agent's join"
echo "(the agents were started at the same moment); MB: peak resident memory (wait4)."
echo
echo "## option costs (the paper run in lockstep, 15,000 steps: CPU of every process per step)"
# CPU per step: the run's processes (herd_launch --resources) plus, for the serve rows, the
# server's own CPU over the run (/proc/PID/stat), over the run's steps. The viewers (Node clients
# like the viewer page: world state and scene) are users' processes, not counted.
printf "| %-26s | %9s | %12s | %9s | %9s |\n" option "steps/s" "CPU us/step" "extra" "goal"
printf "|%s|%s|%s|%s|%s|\n" ---------------------------- ----------- -------------- ----------- -----------
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat" 2> /dev/null || echo 0; }
base_cpu=""
serve_options=()  # herd_logger serve's options for the next row
option_row() {  # LABEL GOAL_PERCENT SERVE_CLIENTS(-1: no serve) [herd_launch options]
  local label="$1" goal="$2" clients="$3"; shift 3
  local serve_pid="" port=$((18900 + domain)) before=0 client_pids=()
  if [ "$clients" -ge 0 ]; then
    "$bin/herd_logger" serve --domain "$domain" --port "$port" "${serve_options[@]}" > /dev/null 2> "$tmp/serve.err" & serve_pid=$!
    for _ in $(seq 200); do grep -q "serving on" "$tmp/serve.err" 2> /dev/null && break; sleep 0.05; done
    for k in $(seq "$clients"); do
      node "$root/tests/serve_client/client.mjs" watch "ws://127.0.0.1:$port/" "$tmp/client$k.json" --deadline 120 \
        > "$tmp/client$k.log" 2>&1 & client_pids+=($!)
    done
    for k in $(seq "$clients"); do
      for _ in $(seq 400); do grep -q subscribed "$tmp/client$k.log" 2> /dev/null && break; sleep 0.05; done
    done
    before=$(cpu_ticks "$serve_pid")
  fi
  local out; out=$("$bin/herd_launch" "$root/scenarios/paper.yaml" --domain "$domain" --resources "$@" 2>&1 || true)
  local serve_s=0
  if [ -n "$serve_pid" ]; then
    serve_s=$(awk -v a="$before" -v b="$(cpu_ticks "$serve_pid")" -v hz="$(getconf CLK_TCK)" 'BEGIN {print (b - a) / hz}')
    kill -INT "$serve_pid" "${client_pids[@]}" 2> /dev/null || true
    wait "$serve_pid" "${client_pids[@]}" 2> /dev/null || true
  fi
  domain=$((domain + 1))
  local steps; steps=$(echo "$out" | sed -n 's/.*(\([0-9]*\) steps); .*/\1/p' | tail -1)
  local rate; rate=$(echo "$out" | sed -n 's/.*(\([0-9.]*\) steps\/s).*/\1/p' | tail -1)
  local cpu; cpu=$(echo "$out" | awk -v s="$serve_s" -v n="${steps:-0}" \
    '/herd_launch: resources/ {c += $(NF-1)} END {if (n > 0) printf "%.0f", 1e6 * (c + s) / n}')
  if [ -z "$cpu" ] || [ -z "$steps" ]; then printf "| %-26s | failed: %s |\n" "$label" "$(echo "$out" | tail -1)"; return; fi
  local extra="-"
  if [ -z "$base_cpu" ]; then base_cpu="$cpu"; else extra=$(awk -v c="$cpu" -v b="$base_cpu" 'BEGIN {printf "%+.0f%%", 100 * (c - b) / b}'); fi
  printf "| %-26s | %9.0f | %12s | %9s | %9s |\n" "$label" "$rate" "$cpu" "$extra" "$goal"
}
option_row "none (the baseline)" "-" -1
option_row "standby (--standby)" "<= +10%" -1 --standby
option_row "serve, no client" "<= +5%" 0
if [ -d "$root/tests/serve_client/node_modules/@foxglove/ws-protocol" ]; then
  option_row "serve, 3 viewers" "<= +25%" 3
  # Viewers at a display rate: each gets 30 turns a second of each channel's newest per agent.
  serve_options=(--max-rate 30); option_row "serve, 3 viewers, 30 Hz" "<= +25%" 3; serve_options=()
else
  printf "| %-26s | skipped: tests/serve_client's npm packages are missing (tools/test.sh installs them) |\n" "serve, 3 viewers"
fi
"$root/tools/security/make-keys.sh" "$tmp/keys" > /dev/null 2>&1 && option_row "secured (--security)" "<= +100%" -1 --security "$tmp/keys" ||
  printf "| %-26s | skipped: make-keys.sh failed |\n" "secured (--security)"
