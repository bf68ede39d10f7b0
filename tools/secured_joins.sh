#!/usr/bin/env bash
# How secured runs join, over N launches (docs/security.md, "Why secured handshakes get stuck"):
# each launch is herd_launch of two_attackers_obstacles.yaml cut to --seconds (world, north, east,
# d1..d6) with a keystore made by make-keys.sh --attacker-ids north,east --defenders 6. One line
# per launch (exit code, join time, each kind of renewal, load), then the summary: launches with a
# 10 s renewal, early (3 s handshake watch) renewals, join median and worst.
# Usage: tools/secured_joins.sh [N] [--domain D] [--seconds S] [--keep DIR]
#   N           launches (default 20)
#   --domain D  DDS domain id (default 178; give each concurrent measurement its own)
#   --seconds S simulated seconds of each run (default 10)
#   --keep DIR  keep each launch's log and output in DIR (default: a temporary directory, removed)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
launches=20; domain=178; seconds=10; keep=""
while [ $# -gt 0 ]; do
  case "$1" in
    --domain) domain="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    [0-9]*) launches="$1"; shift ;;
    *) echo "secured_joins.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
source "$root/tools/setup.sh"
[ -x "$HERDING_BUILD/bin/herd_launch" ] || { herding_install_packages; herding_build; }
bin="$HERDING_BUILD/bin"

work="${keep:-$(mktemp -d)}"
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
"$root/tools/security/make-keys.sh" "$work/keys" --defenders 6 --attacker-ids north,east > /dev/null
sed "s/^duration: .*/duration: $seconds/" "$root/scenarios/two_attackers_obstacles.yaml" > "$work/scenario.yaml"

joins=()
with_10s=0; early=0; failed=0
for i in $(seq 1 "$launches"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  log="$work/launch_$i.log"
  rc=0
  timeout -s INT $((seconds + 120)) "$bin/herd_launch" "$work/scenario.yaml" --security "$work/keys" \
    --domain "$domain" --out "$work/run_$i" > "$log" 2>&1 || rc=$?
  join=$(grep -o 'all [0-9]* agents joined in [0-9.]* s' "$log" | awk '{print $6}' || true)
  renew_10s=$(grep -c 'after 10 s; renewing our participant' "$log" || true)
  renew_3s=$(grep -c 'no handshake with the world in 3 s' "$log" || true)
  printf 'launch %d: exit %d, joined in %s s, 10 s renewals %d, 3 s renewals %d, load %s\n' \
    "$i" "$rc" "${join:-(never)}" "$renew_10s" "$renew_3s" "$load"
  [ "$renew_10s" -eq 0 ] || with_10s=$((with_10s + 1))
  early=$((early + renew_3s))
  if [ -n "$join" ]; then joins+=("$join"); else failed=$((failed + 1)); fi
  [ -n "$keep" ] || rm -rf "$work/run_$i"
done

if [ "${#joins[@]}" -gt 0 ]; then
  read -r median worst < <(printf '%s\n' "${joins[@]}" | sort -g |
    awk '{v[NR] = $1} END {m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; print m, v[NR]}')
else
  median="-"; worst="-"
fi
echo "secured joins over $launches launches: $with_10s with a 10 s renewal, $early early (3 s) renewals," \
  "$failed never joined; join median $median s, worst $worst s"
