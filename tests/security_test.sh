#!/usr/bin/env bash
# DDS Security (docs/security.md). Usage: security_test.sh CASE BUILD_DIR SOURCE_DIR
#   secured_run     a secured lockstep run (and a secured recorder) gives herd_sim's trajectory
#   intruder        a participant without a certificate sees none of the project's endpoints and
#                   cannot steer d1; without security the same intruder does steer it (control)
#   wrong_identity  d2's identity can neither create a writer in d1's partition nor, from its own,
#                   have commands for d1 applied
#   wire            on UDP loopback (no shared memory), no packet of a secured run holds the
#                   scenario's name, its YAML or a start position; an unsecured run's do (control)
#   bad_files       a missing, expired, foreign or mismatched certificate or key, and bad
#                   permissions: exit 2 with the file and what is wrong
# Each case makes its own keystore with tools/security/make-keys.sh and has its own domain ids.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"
BIN="$BUILD/bin"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
keys="$tmp/keys"
"$SRC/tools/security/make-keys.sh" "$keys" > /dev/null || { echo "FAIL: make-keys.sh"; exit 1; }
short_scenario() {  # $1 duration, $2 output file
  sed "s/^duration: .*/duration: $1/" "$SRC/scenarios/paper.yaml" > "$2"
}
steps_per_s() { grep -o '([0-9.]* steps/s)' "$1" | tr -d '()' | awk '{print $1}'; }
# An interrupted run's trajectory.csv is herd_sim's (of $tmp/sim) up to where it stopped.
prefix_of_sim() {
  local lines; lines=$(wc -l < "$1")
  [ "$lines" -gt 1000 ] && [ "$lines" -le "$(wc -l < "$tmp/sim/trajectory.csv")" ] && head -n "$lines" "$tmp/sim/trajectory.csv" | cmp -s - "$1"
}

case "$case_name" in
secured_run)
  "$BIN/herd_sim" "$SRC/scenarios/paper.yaml" --out "$tmp/sim" > /dev/null
  start_ns=$(date +%s%N)
  timeout 180 "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain 71 --security "$keys" \
    --out "$tmp/sec" --record "$tmp/run.mcap" > "$tmp/sec.log" 2>&1; rc=$?
  check "a secured herd_launch exits 0 (rc $rc)" '[ $rc -eq 0 ]'
  check "secured trajectory.csv equals herd_sim's, byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/sec/trajectory.csv"'
  states=$("$BIN/herd_logger" info "$tmp/run.mcap" | sed -n 's/.*herding\/world_state .*: \([0-9]*\) messages/\1/p')
  check "the secured recorder (logger identity) got every world state (${states:-none} of >= 15001)" '[ "${states:-0}" -ge 15001 ]'
  timeout 180 "$BIN/herd_launch" "$SRC/scenarios/paper.yaml" --domain 72 --out "$tmp/plain" > "$tmp/plain.log" 2>&1; rc=$?
  check "the same run unsecured exits 0 (rc $rc)" '[ $rc -eq 0 ]'
  [ $rc -eq 0 ] || grep -v "joining\|joined" "$tmp/plain.log" | tail -8
  echo "  secured: $(steps_per_s "$tmp/sec.log") steps/s; unsecured: $(steps_per_s "$tmp/plain.log") steps/s (paper, lockstep)"
  [ $fails -eq 0 ] || tail -5 "$tmp/sec.log"
  ;;
intruder)
  # A long run, interrupted once the intruder is done: its trajectory must be herd_sim's, step for
  # step, up to where it stopped (the intruder acts while the run is certainly under way).
  short_scenario 1000 "$tmp/long.yaml"
  "$BIN/herd_sim" "$tmp/long.yaml" --out "$tmp/sim" > /dev/null
  # Secured: the intruder has no certificate.
  start "$BIN/herd_launch" "$tmp/long.yaml" --domain 73 --security "$keys" --out "$tmp/sec"
  launch=${pids[-1]}
  wait_for_steps "$tmp/sec" 120 || echo "FAIL: the secured run did not start"
  timeout 60 "$BIN/../tests/intruder" 73 d1 3 > "$tmp/intruder.log" 2>&1
  kill -INT "$launch"; wait "$launch"; rc=$?
  check "the secured run stops on SIGINT (rc $rc)" '[ $rc -eq 130 ]'
  check "the intruder discovers no endpoint of the project's topics" 'grep -q "discovered 0 writers and 0 readers" "$tmp/intruder.log"'
  check "the intruder reads no world state" 'grep -q "read 0 world states" "$tmp/intruder.log"'
  check "the secured world applied none of its commands: herd_sim's trajectory up to the stop" 'prefix_of_sim "$tmp/sec/trajectory.csv"'
  check "and never even saw them" 'grep -q "\"rejected_commands\": 0" "$tmp/sec/summary.json"'
  # Control: without security the same intruder takes d1 over.
  start "$BIN/herd_launch" "$tmp/long.yaml" --domain 74 --out "$tmp/plain"
  launch=${pids[-1]}
  wait_for_steps "$tmp/plain" 120 || echo "FAIL: the unsecured run did not start"
  timeout 60 "$BIN/../tests/intruder" 74 d1 3 > "$tmp/intruder_plain.log" 2>&1  # 3 s: a race, many chances
  kill -INT "$launch"; wait "$launch"
  check "control: without security the intruder reads the world state" '! grep -q "read 0 world states" "$tmp/intruder_plain.log"'
  check "control: without security its commands change the trajectory" '! prefix_of_sim "$tmp/plain/trajectory.csv"'
  cat "$tmp/intruder.log" "$tmp/intruder_plain.log"
  ;;
wrong_identity)
  short_scenario 1000 "$tmp/long.yaml"
  "$BIN/herd_sim" "$tmp/long.yaml" --out "$tmp/sim" > /dev/null
  start "$BIN/herd_launch" "$tmp/long.yaml" --domain 75 --security "$keys" --out "$tmp/sec"
  launch=${pids[-1]}
  wait_for_steps "$tmp/sec" 120 || echo "FAIL: the secured run did not start"
  # d2's identity, writing in d1's partition (refused when the writer is made) and, from its own
  # partition, samples that name d1 (the world refuses them), for 1 s once its writer matched.
  timeout 60 "$BIN/../tests/intruder" 75 d1 1 "$keys" d2 d1 > "$tmp/as_d1.log" 2>&1 &
  timeout 60 "$BIN/../tests/intruder" 75 d1 1 "$keys" d2 d2 > "$tmp/from_d2.log" 2>&1
  wait $!
  kill -INT "$launch"; wait "$launch"; rc=$?
  check "the secured run stops on SIGINT (rc $rc)" '[ $rc -eq 130 ]'
  check "d2's identity cannot make a writer in d1's partition" \
    'grep -q "cannot create a writer on herding/command in partition .d1. (refused by access control" "$tmp/as_d1.log"'
  check "d2's identity wrote commands naming d1 from its own partition, once matched" '! grep -q "(0 once matched)" "$tmp/from_d2.log"'
  check "the world refused them" 'grep -q "\"rejected_commands\": [1-9]" "$tmp/sec/summary.json"'
  check "the trajectory is herd_sim's up to the stop" 'prefix_of_sim "$tmp/sec/trajectory.csv"'
  cat "$tmp/as_d1.log" | grep intruder; grep intruder "$tmp/from_d2.log"
  ;;
wire)
  command -v tcpdump > /dev/null || { echo "tcpdump is not installed (tools/setup.sh installs it)"; exit 77; }
  [ "$(id -u)" -eq 0 ] || { echo "needs root to capture"; exit 77; }
  short_scenario 2 "$tmp/short.yaml"
  # A host of our own with loopback only: the capture sees every packet, and nothing leaves it.
  ns="hdsec$$"
  ip netns add "$ns" || { echo "cannot create a network namespace"; exit 77; }
  trap 'ip netns del "$ns" 2> /dev/null; cleanup' EXIT
  ip -n "$ns" link set lo up
  ip -n "$ns" link set lo multicast on
  ip -n "$ns" route add 224.0.0.0/4 dev lo
  capture() {  # domain, pcap, extra launch flags...
    local domain="$1" pcap="$2"; shift 2
    ip netns exec "$ns" tcpdump -i lo -U -w "$pcap" udp > "$tmp/tcpdump_$domain.log" 2>&1 &
    local dump=$!
    pids+=($dump)
    wait_for_line "$tmp/tcpdump_$domain.log" "listening on lo" 10 > /dev/null || echo "FAIL: tcpdump did not start"
    ip netns exec "$ns" env FASTRTPS_DEFAULT_PROFILES_FILE="$SRC/docker/fastdds_udp.xml" timeout 120 \
      "$BIN/herd_launch" "$tmp/short.yaml" --domain "$domain" "$@" > "$tmp/launch_$domain.log" 2>&1
    kill -INT $dump; wait $dump
  }
  capture 76 "$tmp/secured.pcap" --security "$keys"
  capture 77 "$tmp/plain.pcap"
  # What must not travel in clear: the name, words of the YAML, the attacker's start (20, 48) as the
  # two little-endian doubles of the world state, and a defender's position at step 1.
  find_plain() {  # pcap: prints what of the above it holds
    /usr/bin/python3 - "$1" <<'PY'
import struct, sys
data = open(sys.argv[1], 'rb').read()
needles = {'name': b'paper-acc2019', 'yaml': b'max_speed', 'start position': struct.pack('<dd', 20.0, 48.0)}
print(len(data), ' '.join(k for k, v in needles.items() if v in data))
PY
  }
  read -r secured_bytes secured_found < <(find_plain "$tmp/secured.pcap")
  read -r plain_bytes plain_found < <(find_plain "$tmp/plain.pcap")
  check "the secured capture is not empty ($secured_bytes bytes)" '[ "$secured_bytes" -gt 100000 ]'
  check "no secured packet holds the scenario name, its YAML or a start position (found: ${secured_found:-nothing})" '[ -z "${secured_found:-}" ]'
  check "control: the unsecured capture holds all three (found: ${plain_found:-nothing})" '[ "${plain_found:-}" = "name yaml start position" ]'
  ;;
bad_files)
  run_defender() {  # keystore: runs d1 against it, no world needed
    timeout 30 "$BIN/herd_defender" --id d1 --domain 78 --join-timeout 1 --security "$1" > "$tmp/out" 2>&1; echo $?
  }
  variant() { rm -rf "$tmp/v"; cp -r "$keys" "$tmp/v"; }
  expect() {  # what, exit code, message (a fixed string)
    local code="$2" message="$3"
    check "$1: exit 2 (got $code)" '[ "$code" -eq 2 ]'
    check "$1: says '$message'" 'grep -qF -- "$message" "$tmp/out"' || cat "$tmp/out"
  }
  variant; rm "$tmp/v/d1/cert.pem"
  expect "missing certificate" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/cert.pem: cannot read it (No such file or directory)"
  # An expired certificate for d1's own key, issued by the right CA.
  variant
  mkdir -p "$tmp/ca"; : > "$tmp/ca/index.txt"; echo 1000 > "$tmp/ca/serial"
  printf '[ca]\ndefault_ca=c\n[c]\ndatabase=%s/index.txt\nserial=%s/serial\nnew_certs_dir=%s\ndefault_md=sha256\npolicy=p\n[p]\ncommonName=supplied\n' \
    "$tmp/ca" "$tmp/ca" "$tmp/ca" > "$tmp/ca/ca.cnf"
  openssl req -new -key "$tmp/v/d1/key.pem" -subj "/CN=d1" -out "$tmp/ca/d1.csr" 2> /dev/null
  openssl ca -batch -config "$tmp/ca/ca.cnf" -cert "$keys/identity_ca.pem" -keyfile "$keys/private/identity_ca.key.pem" \
    -in "$tmp/ca/d1.csr" -out "$tmp/v/d1/cert.pem" -startdate 20200101000000Z -enddate 20200102000000Z -notext 2> /dev/null
  expect "expired certificate" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/cert.pem: certificate expired on Jan  2 00:00:00 2020 GMT"
  # A certificate from another keystore's CA.
  "$SRC/tools/security/make-keys.sh" "$tmp/other" > /dev/null
  variant; cp "$tmp/other/d1/cert.pem" "$tmp/other/d1/key.pem" "$tmp/v/d1/"
  expect "certificate of another CA" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/cert.pem: certificate not issued by the identity CA $tmp/v/identity_ca.pem"
  variant; cp "$keys/d2/key.pem" "$tmp/v/d1/key.pem"
  expect "key of another identity" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/key.pem: does not belong to the certificate $tmp/v/d1/cert.pem"
  variant; cp "$keys/d2/permissions.p7s" "$tmp/v/d1/permissions.p7s"
  expect "permissions of another identity" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/permissions.p7s: grants nothing to this identity's subject 'CN=d1'"
  variant; sed -i 's/herding\/command/herding\/world_state/' "$tmp/v/d1/permissions.p7s"
  expect "tampered permissions" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/permissions.p7s: signature does not verify against the permissions CA"
  variant; cp "$tmp/other/governance.p7s" "$tmp/v/governance.p7s"
  expect "governance signed by another CA" "$(run_defender "$tmp/v")" "security: $tmp/v/governance.p7s: signature does not verify against the permissions CA $tmp/v/permissions_ca.pem"
  variant; echo "not a certificate" > "$tmp/v/identity_ca.pem"
  expect "garbage CA file" "$(run_defender "$tmp/v")" "security: $tmp/v/identity_ca.pem: not a PEM X.509 certificate"
  timeout 30 "$BIN/herd_world" "$SRC/scenarios/paper.yaml" --domain 78 --join-timeout 1 --security "$tmp/nowhere" > "$tmp/out" 2>&1; rc=$?
  expect "keystore folder missing" "$rc" "--security: Directory does not exist: $tmp/nowhere"
  timeout 30 "$BIN/herd_logger" play "$tmp/none.mcap" --domain 78 --security "$keys" > "$tmp/out" 2>&1; rc=$?
  check "the logger's identity may not write: play is refused (rc $rc)" '[ $rc -ne 0 ]'
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
finish
