#!/usr/bin/env bash
# End-to-end checks of the command-line tools: exit codes, files and messages.
set -u
BIN="$1"; SRC="$2"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"

"$BIN/herd_sim" "$SRC/scenarios/paper.yaml" --out "$tmp/run" > "$tmp/stdout" 2> "$tmp/stderr"; rc=$?
check "herd_sim paper exits 0" '[ $rc -eq 0 ]'
check "summary line says SUCCESS" 'grep -q "SUCCESS, T_s = 74" "$tmp/stdout"'
check "no progress bar when stderr is not a terminal" '[ ! -s "$tmp/stderr" ]'
check "summary.json success true" 'grep -q "\"success\": true" "$tmp/run/summary.json"'
for key in herded t_safe breached max_ratio_E_ao max_ratio_E_do max_ratio_R_dd max_ratio_R_ad max_defender_speed_ratio steps; do
  check "summary.json has $key" 'grep -q "\"$key\":" "$tmp/run/summary.json"'
done
check "trajectory header" '[ "$(head -1 "$tmp/run/trajectory.csv")" = "t,id,x,y,vx,vy" ]'
check "trajectory rows: 4 agents x 15001 states" '[ "$(wc -l < "$tmp/run/trajectory.csv")" -eq 60005 ]'
check "trajectory starts at t=0 with the attacker" '[ "$(sed -n 2p "$tmp/run/trajectory.csv")" = "0,attacker,20,48,0,0" ]'

"$BIN/herd_sim" "$SRC/scenarios/paper.yaml" --duration 10 > "$tmp/short" 2>&1; rc=$?
check "a 10 s run is not a success: exit 1" '[ $rc -eq 1 ]'

"$BIN/herd_sim" "$SRC/tests/data/invalid/slow_defenders.yaml" > "$tmp/bad" 2>&1; rc=$?
check "invalid scenario exits 2" '[ $rc -eq 2 ]'
check "invalid scenario message names file, line, key, numbers" 'grep -q "slow_defenders.yaml:17: defenders.max_speed (0.8) must exceed attacker.max_speed (1)" "$tmp/bad"'
"$BIN/herd_sim" /nonexistent.yaml > /dev/null 2>&1; rc=$?
check "missing file exits 2" '[ $rc -eq 2 ]'
"$BIN/herd_sim" "$SRC/scenarios/paper.yaml" --duration nan > /dev/null 2>&1; rc=$?
check "bad --duration exits 2" '[ $rc -eq 2 ]'
"$BIN/herd_sim" --bogus > /dev/null 2>&1; rc=$?
check "unknown option exits 2" '[ $rc -eq 2 ]'
for args in "herd_world $SRC/scenarios/paper.yaml" "herd_defender --id d1" "herd_launch $SRC/scenarios/paper.yaml"; do
  read -r tool rest <<< "$args"
  "$BIN/$tool" $rest --reliability sometimes > "$tmp/rel" 2>&1; rc=$?
  check "$tool refuses --reliability sometimes, naming the choices" '[ $rc -eq 2 ] && grep -q -- "--reliability: sometimes not in {reliable,best-effort}" "$tmp/rel"'
done
"$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --print > "$tmp/print"
"$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --print --reliability best-effort > "$tmp/print_be"
check "printed commands (for other machines) keep the reliable default" '! grep -q -- "--reliability" "$tmp/print"'
check "unless best-effort is asked: every process but the recorder gets it" '[ "$(grep -c -- "--reliability best-effort" "$tmp/print_be")" -eq 5 ]'
"$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --print --mode realtime > "$tmp/print_rt"
"$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --print --world-nice -5 --agent-cpus 0 > "$tmp/print_knobs"
check "printed real-time commands carry no nice value of this machine's" '! grep -q -- "--nice" "$tmp/print_rt"'
check "--world-nice goes to the world, --agent-cpus to the four agents" \
  '[ "$(grep -c -- "herd_world .*--nice -5" "$tmp/print_knobs")" -eq 1 ] && [ "$(grep -c -- "--cpus 0" "$tmp/print_knobs")" -eq 4 ]'
"$BIN/herd_defender" --id d1 --cpus 3-1 > "$tmp/cpus" 2>&1; rc=$?
check "a backward CPU range is refused with exit 2, saying so" '[ $rc -eq 2 ] && grep -q "the range .3-1. runs backwards" "$tmp/cpus"'
"$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --world-cpus 0,x > "$tmp/cpus" 2>&1; rc=$?
check "herd_launch names its own option in the error" '[ $rc -eq 2 ] && grep -q -- "--world-cpus .0,x.: .x. is not a CPU number" "$tmp/cpus"'
# Refused before any participant exists (so no traffic on the domain).
HERDING_MULTICAST_STATES=yes timeout 20 "$BIN/herd_defender" --id d1 --domain 232 > "$tmp/env" 2>&1; rc=$?
check "a HERDING_MULTICAST_STATES other than 0 or 1 is refused with exit 2, saying so" \
  '[ $rc -eq 2 ] && grep -q "HERDING_MULTICAST_STATES is .yes.: 1 (multicast world states, the default) or 0 (unicast)" "$tmp/env"'
"$BIN/herd_logger" serve --max-rate -3 > "$tmp/num" 2>&1; rc=$?
check "a negative --max-rate is refused with exit 2, saying what it takes" '[ $rc -eq 2 ] && grep -qx -- "--max-rate: must be a number >= 0, not .-3." "$tmp/num"'
"$BIN/herd_world" "$SRC/scenarios/paper.yaml" --rate 0 > "$tmp/num" 2>&1; rc=$?
check "a zero --rate too (a number > 0)" '[ $rc -eq 2 ] && grep -qx -- "--rate: must be a number > 0, not .0." "$tmp/num"'
for tool in herd_sim herd_field herd_metrics bench_core make_scale_scenario herd_world herd_attacker herd_defender herd_launch herd_logger bench_dds; do
  "$BIN/$tool" --help > "$tmp/help" 2>&1; rc=$?
  check "$tool --help exits 0" '[ $rc -eq 0 ] && grep -q -- "--help" "$tmp/help"'
done

printf '15,37\n15,38.6\nnot,a,point\n' | "$BIN/herd_field" "$SRC/scenarios/paper.yaml" > "$tmp/field" 2> "$tmp/field_err"; rc=$?
check "herd_field header" '[ "$(head -1 "$tmp/field")" = "x,y,fx,fy,sigma" ]'
check "herd_field spot value" 'grep -q "^15,38.6,-0.80974" "$tmp/field"'
check "herd_field rejects a bad line with exit 2" '[ $rc -eq 2 ] && grep -q "stdin:3" "$tmp/field_err"'
"$BIN/herd_field" "$SRC/scenarios/paper.yaml" --grid 0 1 0 1 0.5 > "$tmp/grid"; rc=$?
check "herd_field --grid samples 3x3 points" '[ $rc -eq 0 ] && [ "$(wc -l < "$tmp/grid")" -eq 10 ]'

for n in 2 3 7 10 30 64 100; do
  "$BIN/make_scale_scenario" $n --out "$tmp/scale$n.yaml"; rc=$?
  "$BIN/herd_sim" "$tmp/scale$n.yaml" --duration 0.1 > /dev/null 2>&1; sim=$?
  check "make_scale_scenario $n gives a scenario the loader accepts" '[ $rc -eq 0 ] && [ $sim -ne 2 ]'
done
"$BIN/make_scale_scenario" 101 > /dev/null 2>&1; rc=$?
check "make_scale_scenario refuses N > 100" '[ $rc -eq 2 ]'

# herd_batch: deterministic for a seed, whatever the thread count; failures replay in herd_sim.
"$BIN/herd_batch" --count 12 --seed 5 --jobs 2 --out "$tmp/batch_a" > "$tmp/table_a"; rc=$?
"$BIN/herd_batch" --count 12 --seed 5 --jobs 1 --out "$tmp/batch_b" > "$tmp/table_b"
check "herd_batch exits 0" '[ $rc -eq 0 ]'
check "the same seed gives the same table and CSV on 1 or 2 threads" 'cmp -s "$tmp/table_a" "$tmp/table_b" && cmp -s "$tmp/batch_a/batch.csv" "$tmp/batch_b/batch.csv"'
check "the table has the success rate" 'grep -q "^success (herded, safe, in bounds) *[0-9.]*%" "$tmp/table_a"'
failed=$(ls "$tmp/batch_a"/failed_*.yaml 2>/dev/null | head -1)
if [ -n "$failed" ]; then
  idx=$(basename "$failed" .yaml | cut -d_ -f2)
  "$BIN/herd_sim" "$failed" --out "$tmp/replay" > /dev/null; rc=$?
  want=$(awk -F, -v i="$idx" '$1==i {print $11}' "$tmp/batch_a/batch.csv")
  got=$(grep -o '"max_ratio_R_ad": [0-9.e+-]*' "$tmp/replay/summary.json" | awk '{print $2}')
  check "a failing scenario replays exactly in herd_sim (R_ad $want vs $got, exit $rc)" '[ $rc -eq 1 ] && awk -v a="$want" -v b="$got" "BEGIN{exit !(a==b)}"'
fi

# The safe approach's goal (docs/evaluation.md): at least 95% strict success, no breach. 100 layouts
# of seed 1 (98% measured); the whole 500 run in docs/evaluation.md.
"$BIN/herd_batch" --count 100 --seed 1 --jobs 2 --approach safe > "$tmp/table_safe"
rate=$(sed -n 's/^success (herded, safe, in bounds) *\([0-9.]*\)%.*/\1/p' "$tmp/table_safe")
check "safe approach succeeds in >= 95% of 100 random layouts ($rate%)" 'awk -v r="$rate" "BEGIN{exit !(r >= 95)}"'
check "safe approach never breaches P on them" 'grep -q "^breach of P *0.0%" "$tmp/table_safe"'

# Robots as they are (docs/evaluation.md): with the safe approach on the same 100 layouts, unicycle
# defenders at 2 rad/s, double integrators at 2 m/s^2, and noise 0.1 m with a 5-step delay each
# succeed within 5 points of single integrators, and never breach P; a failing layout replays in
# herd_sim with its dynamics and sensing; a malformed --dynamics is refused.
for robots in "--dynamics unicycle:2" "--dynamics double_integrator:2" "--noise 0.1 --delay 5"; do
  rm -rf "$tmp/robots"  # each batch's own failing layouts
  # shellcheck disable=SC2086
  "$BIN/herd_batch" --count 100 --seed 1 --jobs 2 --approach safe $robots --out "$tmp/robots" > "$tmp/table_robots"
  robots_rate=$(sed -n 's/^success (herded, safe, in bounds) *\([0-9.]*\)%.*/\1/p' "$tmp/table_robots")
  check "$robots: >= $rate - 5% of 100 random layouts ($robots_rate%), no breach" \
    'awk -v r="$robots_rate" -v b="$rate" "BEGIN{exit !(r >= b - 5)}" && grep -q "^breach of P *0.0%" "$tmp/table_robots"'
done
check "the table names the sensing" 'head -1 "$tmp/table_robots" | grep -q "noise 0.1 m, delay 5 steps"'
# Layouts that fail with noise and delay are rare (none of these 100): those of a wider noise.
"$BIN/herd_batch" --count 30 --seed 1 --jobs 2 --approach safe --noise 0.4 --delay 5 --out "$tmp/noisy" > /dev/null
failed=$(ls "$tmp/noisy"/failed_*.yaml 2>/dev/null | head -1)
check "some layouts fail with 0.4 m of noise" '[ -n "$failed" ]'

if [ -n "$failed" ]; then
  idx=$(basename "$failed" .yaml | cut -d_ -f2)
  "$BIN/herd_sim" "$failed" --out "$tmp/replay_robots" > /dev/null
  want=$(awk -F, -v i="$idx" '$1==i {print $11}' "$tmp/noisy/batch.csv")
  got=$(grep -o '"max_ratio_R_ad": [0-9.e+-]*' "$tmp/replay_robots/summary.json" | awk '{print $2}')
  check "a failing noisy layout replays exactly (R_ad $want vs $got)" 'grep -q "^sensing:" "$failed" && awk -v a="$want" -v b="$got" "BEGIN{exit !(a==b)}"'
fi
"$BIN/herd_batch" --count 1 --dynamics tank:3 > /dev/null 2> "$tmp/bad_dynamics"; rc=$?
check "herd_batch refuses --dynamics tank:3 (exit $rc)" '[ $rc -eq 2 ] && grep -q "single_integrator, unicycle" "$tmp/bad_dynamics"'

# Several attackers (docs/evaluation.md): a scenario with `attacker:` gives the bytes it gave
# before them, trajectory and summary, for every shipped one-attacker layout.
while read -r trajectory_sha summary_sha name; do
  case "$trajectory_sha" in "#"*|"") continue ;; esac
  "$BIN/herd_sim" "$SRC/scenarios/$name.yaml" --out "$tmp/one_$name" > /dev/null
  got_t=$(sha256sum < "$tmp/one_$name/trajectory.csv" | cut -c1-64)
  got_s=$(sha256sum < "$tmp/one_$name/summary.json" | cut -c1-64)
  check "$name.yaml (one attacker) gives today's trajectory.csv and summary.json bytes" \
    '[ "$got_t" = "$trajectory_sha" ] && [ "$got_s" = "$summary_sha" ]'
done < "$SRC/tests/data/one_attacker_sha256.txt"

# Several attackers: rows a1, a2 then d1..d6; summary.json's attackers list; herd_metrics reads it.
"$BIN/herd_sim" "$SRC/scenarios/two_attackers.yaml" --out "$tmp/two" > "$tmp/two.out"; rc=$?
check "two_attackers.yaml succeeds (exit $rc)" '[ $rc -eq 0 ] && grep -q "SUCCESS (2/2 attackers herded)" "$tmp/two.out"'
check "trajectory rows: 8 agents x 15001 states, a1 first" '[ "$(wc -l < "$tmp/two/trajectory.csv")" -eq 120009 ] && [ "$(sed -n 2p "$tmp/two/trajectory.csv" | cut -d, -f2)" = a1 ] && [ "$(sed -n 4p "$tmp/two/trajectory.csv" | cut -d, -f2)" = d1 ]'
# Both end trapped in S, close enough to be one group (a1's) with one team of all six.
check "summary.json lists both attackers with their group and its team" \
  "python3 -c 'import json,sys; a=json.load(open(\"$tmp/two/summary.json\"))[\"attackers\"]; sys.exit(not ([x[\"id\"] for x in a]==[\"a1\",\"a2\"] and all(x[\"herded\"] and not x[\"breached\"] and x[\"group\"]==\"a1\" and x[\"t_safe\"] for x in a) and sorted(set(sum([x[\"team\"] for x in a],[])))==sorted([\"d%d\"%i for i in range(1,7)])))'"
"$BIN/herd_metrics" "$SRC/scenarios/two_attackers.yaml" "$tmp/two/trajectory.csv" > "$tmp/two_metrics"; rc=$?
check "herd_metrics reads a two-attacker trajectory (exit $rc, 15001 rows)" '[ $rc -eq 0 ] && [ "$(wc -l < "$tmp/two_metrics")" -eq 15002 ]'
"$BIN/herd_batch" --attackers 2 --count 100 --seed 1 --jobs 2 --approach safe --out "$tmp/batch2" > "$tmp/table2"
check "herd_batch --attackers 2 says so and counts every attacker" 'grep -q "2 attackers" "$tmp/table2" && grep -q "^attackers herded (of every one)" "$tmp/table2" && awk -F, "NR>1 && \$13!=2 {exit 1}" "$tmp/batch2/batch.csv"'
# The goal for two attackers (docs/evaluation.md): at least 95% success with the safe approach, no
# breach, a third of the layouts with the attackers starting together; 100 layouts of seed 1 here
# (the 500 in the doc).
rate=$(sed -n 's/^success (herded, safe, in bounds) *\([0-9.]*\)%.*/\1/p' "$tmp/table2")
check "two attackers: the safe approach succeeds in >= 95% of 100 random layouts ($rate%)" 'awk -v r="$rate" "BEGIN{exit !(r >= 95)}"'
check "two attackers: no breach of P on them" 'grep -q "^breach of P *0.0%" "$tmp/table2"'

# The animation (tools/plot.py --animate): run.gif with one frame per speedup/fps seconds of the run.
if /usr/bin/python3 -c "import matplotlib, PIL" 2> /dev/null; then
  "$BIN/herd_sim" "$SRC/scenarios/two_attackers.yaml" --duration 20 --out "$tmp/anim" > /dev/null
  /usr/bin/python3 "$SRC/tools/plot.py" "$tmp/anim" --scenario "$SRC/scenarios/two_attackers.yaml" --bin "$BIN" \
    --animate --speedup 10 --fps 5 > "$tmp/anim.out" 2>&1; rc=$?
  frames=$(/usr/bin/python3 -c "from PIL import Image; im = Image.open('$tmp/anim/run.gif'); print(im.n_frames)" 2> /dev/null)
  check "plot.py --animate writes run.gif: 20 s at 10x and 5 fps is 11 frames (rc $rc, ${frames:-no} frames)" '[ $rc -eq 0 ] && [ "$frames" = 11 ]'
  check "plot.py --animate refuses a zero speed-up" '! /usr/bin/python3 "$SRC/tools/plot.py" "$tmp/anim" --scenario "$SRC/scenarios/two_attackers.yaml" --bin "$BIN" --animate --speedup 0 > /dev/null 2>&1'
else
  echo "FAIL: /usr/bin/python3 lacks matplotlib or PIL (tools/setup.sh installs them)"; fails=$((fails+1))
fi

case_name=cli finish
