#!/usr/bin/env bash
# DDS Security (docs/security.md). Usage: security_test.sh CASE BUILD_DIR SOURCE_DIR
#   secured_run     a secured lockstep run (and a secured recorder) gives herd_sim's trajectory
#   intruder        a participant without a certificate sees none of the project's endpoints and
#                   cannot steer d1; without security the same intruder does steer it (control)
#   wrong_identity  d2's identity can neither create a writer in d1's partition nor, from its own,
#                   have commands for d1 applied
#   wire            on UDP loopback (no shared memory), no packet of a secured run holds the
#                   scenario's name, its YAML or a start position; an unsecured run's do (control)
#   bad_files       a missing, expired, foreign or mismatched certificate or key, bad permissions,
#                   a missing or bad roster: exit 2 with the file and what is wrong
#   hidden_roles    a secured run captured with tcpdump (in a network namespace, else on loopback):
#                   no clear text of any packet (names, properties, certificates, permissions)
#                   holds an id, a role or herd_, nor does an unsecured herd_logger list; the
#                   secured list shows every agent by id; control: an unsecured run's do
#   keystore        make-keys.sh: ids only in the roster, never in a subject or a permissions
#                   document; --attackers M makes a1..aM instead of attacker
#   list_counts     herd_logger list on an empty domain counts no endpoint (its own are left out),
#                   secured or not; control: beside another logger it counts that one's
# Each case makes its own keystore with tools/security/make-keys.sh and has its own domain ids.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"
BIN="$BUILD/bin"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
keys="$tmp/keys"
require "make-keys.sh did not make the keystore" "$SRC/tools/security/make-keys.sh" "$keys"
token_of() { awk -v id="$1" '$1 == id { print $2 }' "${2:-$keys}/roster.txt"; }  # an id's opaque token
# Which of the ids matching the regex $1 (and herd_) the text on stdin spells, as whole tokens
# ("herding/world_state" spells world); base64 lines are skipped (random letters and digits).
spelled_ids() {
  local text; text=$(grep -vE '^[A-Za-z0-9+/=]{40,}$' | tr '[:upper:]' '[:lower:]')
  { grep -o "herd_" <<< "$text"; tr -c 'a-z0-9\n' ' ' <<< "$text" | grep -oE "\b($1)\b"; } | sort -u | paste -sd' '
}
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
  require "the secured run did not start" wait_for_steps "$tmp/sec" 120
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
  require "the unsecured run did not start" wait_for_steps "$tmp/plain" 120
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
  require "the secured run did not start" wait_for_steps "$tmp/sec" 120
  # d2's identity, writing in d1's partition (refused when the writer is made) and, from its own
  # partition, samples that name d1 (the world refuses them), for 1 s once its writer matched.
  # (The intruder takes partitions by id: in a secured run, the roster's token of that id.)
  timeout 60 "$BIN/../tests/intruder" 75 d1 1 "$keys" d2 d1 > "$tmp/as_d1.log" 2>&1 &
  timeout 60 "$BIN/../tests/intruder" 75 d1 1 "$keys" d2 d2 > "$tmp/from_d2.log" 2>&1
  wait $!
  kill -INT "$launch"; wait "$launch"; rc=$?
  check "the secured run stops on SIGINT (rc $rc)" '[ $rc -eq 130 ]'
  d1_partition=$(token_of d1)
  check "d2's identity cannot make a writer in d1's partition (its token $d1_partition)" \
    'grep -q "cannot create a writer on herding/command in partition .$d1_partition. (refused by access control" "$tmp/as_d1.log"'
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
    require "tcpdump did not start" wait_for_line "$tmp/tcpdump_$domain.log" "listening on lo" 10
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
  openssl req -new -key "$tmp/v/d1/key.pem" -subj "/CN=$(token_of d1)" -out "$tmp/ca/d1.csr" 2> /dev/null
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
  expect "permissions of another identity" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/permissions.p7s: grants nothing to this identity's subject 'CN=$(token_of d1)'"
  variant; cp "$keys/d2/cert.pem" "$keys/d2/key.pem" "$tmp/v/d1/"
  expect "certificate of another identity" "$(run_defender "$tmp/v")" "security: $tmp/v/d1/cert.pem: certificate of 'CN=$(token_of d2)', not of this identity's 'CN=$(token_of d1)' (the keystore's roster.txt)"
  variant; rm "$tmp/v/roster.txt"
  expect "missing roster" "$(run_defender "$tmp/v")" "security: $tmp/v/roster.txt: cannot read it (No such file or directory); a keystore made before roles were hidden has none"
  variant; echo "d1! $(openssl rand -hex 8)" >> "$tmp/v/roster.txt"
  expect "roster naming an unknown id" "$(run_defender "$tmp/v")" "security: $tmp/v/roster.txt:10: 'd1!' is not an id"
  variant; sed -i '/^d1 /d' "$tmp/v/roster.txt"
  expect "roster without this agent" "$(run_defender "$tmp/v")" "security: $tmp/v/roster.txt: no identity for 'd1'"
  variant; sed -i 's/^d1 .*/d1 d1/' "$tmp/v/roster.txt"
  expect "a token that is an id" "$(run_defender "$tmp/v")" "security: $tmp/v/roster.txt:6: the token of d1 must be 8 to 64 lowercase hex digits, not 'd1'"
  timeout 30 "$BIN/herd_world" "$SRC/scenarios/four_defenders.yaml" --domain 78 --join-timeout 1 --security "$keys" > "$tmp/out" 2>&1; rc=$?
  expect "a world with more agents than the roster" "$rc" "security: $keys/roster.txt: no identity for 'd4'"
  timeout 30 "$BIN/herd_logger" list --domain 78 --duration 0.1 --security "$tmp/v" > "$tmp/out" 2>&1; rc=$?
  expect "the logger with a bad roster" "$rc" "security: $tmp/v/roster.txt:6: the token of d1"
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
hidden_roles)
  # Everything an outsider can read of a secured run: participant discovery and the handshakes
  # (certificates, permissions) travel in clear by design. None of it may say who is who.
  command -v tcpdump > /dev/null || { echo "tcpdump is not installed (tools/setup.sh installs it)"; exit 77; }
  [ "$(id -u)" -eq 0 ] || { echo "needs root to capture"; exit 77; }
  [ -x /usr/bin/python3 ] || { echo "needs /usr/bin/python3 (tools/setup.sh installs it)"; exit 77; }
  short_scenario 1000 "$tmp/long.yaml"
  ids=(attacker d1 d2 d3)
  forbidden="attacker,world,standby,logger,d1,d2,d3"
  # A host of our own with loopback only, as the wire case; without namespaces, the loopback of this
  # machine, filtered to the two domains' ports (7400 + 250 d .. + 249).
  ns="hdroles$$"; in_ns=()
  if ip netns add "$ns" 2> /dev/null; then
    trap 'ip netns del "$ns" 2> /dev/null; cleanup' EXIT
    ip -n "$ns" link set lo up
    ip -n "$ns" link set lo multicast on
    ip -n "$ns" route add 224.0.0.0/4 dev lo
    in_ns=(ip netns exec "$ns"); where="in a network namespace"
  else
    where="on this machine's loopback (no network namespace)"
  fi
  udp=(env FASTRTPS_DEFAULT_PROFILES_FILE="$SRC/docker/fastdds_udp.xml")  # no shared memory: every packet on the wire
  start_capture() {  # domain, pcap
    local base=$((7400 + 250 * $1))
    "${in_ns[@]}" tcpdump -i "$([ ${#in_ns[@]} -gt 0 ] && echo lo || echo any)" -U -w "$2" \
      udp portrange "$base-$((base + 249))" > "$tmp/tcpdump_$1.log" 2>&1 &
    dump=$!; pids+=($dump)
    require "tcpdump did not start" wait_for_line "$tmp/tcpdump_$1.log" "listening on" 10
  }
  stop_capture() { kill -INT "$dump"; wait "$dump"; }
  # The names an unsecured list shows: its participants' first column.
  listed_names() { sed -n '/^participants/,/^topics/p' "$1" | sed '1d;$d' | awk '{print $1}'; }
  ids_in_names() { listed_names "$1" | spelled_ids "${forbidden//,/|}"; }

  # Secured: capture the run and a secured list; then an unsecured list (its own announcements,
  # named herd_logger, are not the run's and stay out of the capture).
  start_capture 180 "$tmp/secured.pcap"
  start "${in_ns[@]}" "${udp[@]}" "$BIN/herd_launch" "$tmp/long.yaml" --domain 180 --mode realtime --rate 100 \
    --security "$keys" --out "$tmp/sec" > "$tmp/launch_180.log" 2>&1
  launch=${pids[-1]}
  require "the secured run did not start" wait_for_steps "$tmp/sec" 120
  # list looks for a fixed window; discovery and the handshakes take what they take: windows of 3,
  # 6, 12.. s until the secured list shows every participant by id and every agent alive (30 s at
  # most). What an insider sees at that moment is what the outsider's list below must not.
  sees_all() {
    for id in world "${ids[@]}"; do grep -qE "^  $id  .*\(as $(token_of "$id")\)" "$tmp/list_secured" || return 1; done
    for id in "${ids[@]}"; do grep -qE "^  $id  (attacker|defender)  alive" "$tmp/list_secured" || return 1; done
  }
  until_seen "$tmp/list_secured" 3 30 sees_all timeout 60 "${in_ns[@]}" "${udp[@]}" "$BIN/herd_logger" list --domain 180 --duration @W@ --security "$keys"
  secured_window=$window
  stop_capture
  # The outsider: windows of 3, 6.. s until it has discovered the run's 5 participants (30 s at
  # most); then the list checked, twice that window (6 s at least): an endpoint or a world state an
  # outsider could see would have had the time to come.
  five() { [ "$(listed_names "$1" | wc -l)" -eq 5 ]; }
  if until_seen "$tmp/list_outsider" 3 30 'five "$tmp/list_outsider"' timeout 60 "${in_ns[@]}" "${udp[@]}" "$BIN/herd_logger" list --domain 180 --duration @W@; then
    outsider_window=$(awk -v w="$window" 'BEGIN { w *= 2; printf "%g", w < 6 ? 6 : (w > 30 ? 30 : w) }')
    timeout 60 "${in_ns[@]}" "${udp[@]}" "$BIN/herd_logger" list --domain 180 --duration "$outsider_window" > "$tmp/list_outsider" 2>&1
  else
    outsider_window=$window
  fi
  kill -INT "$launch"; wait "$launch"; rc=$?
  check "the secured run stops on SIGINT (rc $rc)" '[ $rc -eq 130 ]'
  tokens=$(for id in world "${ids[@]}" logger; do token_of "$id"; done | paste -sd,)
  /usr/bin/python3 "$SRC/tests/clear_text_scan.py" "$tmp/secured.pcap" --words "$forbidden" --substrings herd_ \
    --expect "$tokens,physical_data" > "$tmp/scan_secured"
  summary=$(sed -n 's/^summary //p' "$tmp/scan_secured")
  echo "  secured capture $where: $summary"
  field() { echo "$summary" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
  check "the secured capture holds the run's packets ($(field packets), $(field protected) of them protected RTPS messages)" \
    '[ "$(field packets)" -gt 1000 ] && [ "$(field protected)" -gt 500 ]'
  check "it holds the handshakes: certificates and permissions in clear ($(field certificates) certificates, $(field permissions) permissions documents)" \
    '[ "$(field certificates)" -ge 7 ] && [ "$(field permissions)" -ge 6 ]'
  check "the scan reads the names in clear: every identity's token is there ($(grep -c '^present [0-9a-f]' "$tmp/scan_secured") of 6)" \
    '[ "$(grep -c "^present [0-9a-f]" "$tmp/scan_secured")" -eq 6 ]'
  check "no clear text of the secured capture holds an id, a role or herd_ ($(field texts) texts checked)" \
    '! grep -q "^found" "$tmp/scan_secured"' || grep "^found" "$tmp/scan_secured"
  check "no participant announces its host, user or process id (fastdds.physical_data.*: launch order tells the world)" \
    '! grep -q "^present physical_data" "$tmp/scan_secured"'
  check "the unsecured list sees the run's 5 participants ($(listed_names "$tmp/list_outsider" | wc -l) in $outsider_window s)" \
    '[ "$(listed_names "$tmp/list_outsider" | wc -l)" -eq 5 ]'
  found=$(ids_in_names "$tmp/list_outsider")
  check "their names spell no id, role or herd_ (found: ${found:-nothing})" '[ -z "$found" ]'
  check "the unsecured list sees no endpoint and no world state" \
    '! grep -q "[1-9][0-9]* \(writers\|readers\)" "$tmp/list_outsider" && grep -q "^agents: no world state seen" "$tmp/list_outsider"'
  for id in world "${ids[@]}"; do
    check "the secured list shows $id's participant by id (a $secured_window s window)" 'grep -qE "^  $id  .*\(as $(token_of "$id")\)" "$tmp/list_secured"'
  done
  check "the secured list shows every agent by id, alive" \
    'grep -q "^  attacker  attacker  alive" "$tmp/list_secured" && grep -q "^  d1  defender  alive" "$tmp/list_secured" && grep -q "^  d2  defender  alive" "$tmp/list_secured" && grep -q "^  d3  defender  alive" "$tmp/list_secured"'
  [ $fails -eq 0 ] || { cat "$tmp/list_secured" "$tmp/list_outsider"; tail -5 "$tmp/launch_180.log"; }
  [ -z "${HERDING_KEEP_CAPTURE:-}" ] || cp "$tmp/secured.pcap" "$HERDING_KEEP_CAPTURE"  # to look at it by hand

  # Control: the same capture and list of an unsecured run find the ids (the checks can fail).
  start_capture 181 "$tmp/plain.pcap"
  start "${in_ns[@]}" "${udp[@]}" "$BIN/herd_launch" "$tmp/long.yaml" --domain 181 --mode realtime --rate 100 --out "$tmp/plain" \
    > "$tmp/launch_181.log" 2>&1
  launch=${pids[-1]}
  require "the unsecured run did not start" wait_for_steps "$tmp/plain" 120
  stop_capture
  # Windows of 2, 4.. s until the list has the run's 5 participants (30 s at most).
  until_seen "$tmp/list_plain" 2 30 'five "$tmp/list_plain"' timeout 60 "${in_ns[@]}" "${udp[@]}" "$BIN/herd_logger" list --domain 181 --duration @W@
  kill -INT "$launch"; wait "$launch"
  /usr/bin/python3 "$SRC/tests/clear_text_scan.py" "$tmp/plain.pcap" --words "$forbidden" --substrings herd_ > "$tmp/scan_plain"
  check "control: unsecured, the participants announce their host, user and process id" 'grep -q "physical_data" <(/usr/bin/python3 "$SRC/tests/clear_text_scan.py" "$tmp/plain.pcap" --expect physical_data)'
  plain_found=$(sed -n 's/^found \([^ ]*\) .*/\1/p' "$tmp/scan_plain" | sort -u | paste -sd' ')
  echo "  unsecured capture: $(sed -n 's/^summary //p' "$tmp/scan_plain")"
  check "control: the unsecured capture names the world, the attacker, d1..d3 and herd_ (found: ${plain_found:-nothing})" \
    '[ "$plain_found" = "attacker d1 d2 d3 herd_ world" ]'
  found=$(ids_in_names "$tmp/list_plain")
  check "control: the unsecured run's list names them (found: ${found:-nothing})" '[ "$found" = "attacker d1 d2 d3 herd_ world" ]'
  # Control for certificates and permissions: an old keystore's (CN=d1, partition d1, the topic
  # spelled out), amid random bytes, as a capture would hold them.
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -subj /CN=d1 -days 1 \
    -keyout "$tmp/old_key.pem" -out "$tmp/old_cert.pem" 2> /dev/null
  { head -c 100000 /dev/urandom; cat "$tmp/old_cert.pem"; head -c 1000 /dev/urandom
    printf '\0<permissions><grant name="x"><publish><topics><topic>herding/world_state</topic></topics><partitions><partition>d1</partition></partitions></publish></grant></permissions>\0'
    head -c 1000 /dev/urandom; } > "$tmp/old_handshake.bin"
  /usr/bin/python3 "$SRC/tests/clear_text_scan.py" "$tmp/old_handshake.bin" --words "$forbidden" > "$tmp/scan_old"
  check "control: the scan finds d1 in an old certificate's subject" 'grep -q "^found d1 in .subject=CN = d1" "$tmp/scan_old"'
  check "control: and world and d1 in an old permissions document" \
    'grep -q "^found world in .*herding/world_state" "$tmp/scan_old" && grep -q "^found d1 in .*<partition>d1<" "$tmp/scan_old"'
  ;;
keystore)
  # No DDS: what make-keys.sh writes. Ids live in the roster (and the folder names) only.
  texts() {  # every certificate subject and issuer, and every signed permissions document, of $1
    for f in "$1"/*/cert.pem; do openssl x509 -in "$f" -noout -subject -issuer; done
    for f in "$1"/*/permissions.p7s; do cat "$f"; done
  }
  ids_in() { texts "$1" | spelled_ids "attacker|world|standby|logger|[ad][0-9]+"; }
  found=$(ids_in "$keys")
  check "no subject or permissions document names an id (found: ${found:-nothing})" '[ -z "$found" ]'
  check "the roster holds world, attacker, d1..d3 and logger" \
    '[ "$(grep -v "^#" "$keys/roster.txt" | awk "{print \$1}" | paste -sd" ")" = "world attacker d1 d2 d3 logger" ]'
  check "each certificate's subject is its roster token" \
    '( for id in world attacker d1 d2 d3 logger; do openssl x509 -in "$keys/$id/cert.pem" -noout -subject | grep -q "CN = $(token_of "$id")$" || exit 1; done )'
  check "the world's grant lists the agents' partitions in sorted order (the order says nothing of roles)" \
    '[ "$(grep -o "<partition>[0-9a-f]*</partition>" "$keys/world/permissions.xml" | paste -sd" ")" = "$(for id in attacker d1 d2 d3; do echo "<partition>$(token_of "$id")</partition>"; done | sort | paste -sd" ")" ]'
  "$SRC/tools/security/make-keys.sh" "$tmp/many" --attackers 2 --defenders 2 --standby > /dev/null; rc=$?
  check "make-keys.sh --attackers 2 exits 0 (rc $rc)" '[ $rc -eq 0 ]'
  check "it makes a1, a2 and no attacker" '[ -d "$tmp/many/a1" ] && [ -d "$tmp/many/a2" ] && [ ! -e "$tmp/many/attacker" ] && [ -n "$(token_of a2 "$tmp/many")" ] && [ -z "$(token_of attacker "$tmp/many")" ]'
  found=$(ids_in "$tmp/many")
  check "and names none of them in clear either (found: ${found:-nothing})" '[ -z "$found" ]'
  "$SRC/tools/security/make-keys.sh" "$tmp/bad" --attackers 0 > "$tmp/out" 2>&1; rc=$?
  check "make-keys.sh --attackers 0 is refused (rc $rc)" '[ $rc -eq 2 ] && grep -q "attackers must be a positive integer" "$tmp/out"'
  # Attackers named as a scenario names them (two_attackers_obstacles.yaml: north, east).
  "$SRC/tools/security/make-keys.sh" "$tmp/named" --attacker-ids north,east --defenders 4 > /dev/null; rc=$?
  check "make-keys.sh --attacker-ids north,east exits 0 (rc $rc)" '[ $rc -eq 0 ]'
  check "the roster holds world, north, east, d1..d4 and logger" \
    '[ "$(grep -v "^#" "$tmp/named/roster.txt" | awk "{print \$1}" | paste -sd" ")" = "world north east d1 d2 d3 d4 logger" ] && [ -d "$tmp/named/north" ] && [ ! -e "$tmp/named/attacker" ]'
  found=$(texts "$tmp/named" | spelled_ids "north|east|attacker|world|logger|[ad][0-9]+")
  check "and names none of them in clear (found: ${found:-nothing})" '[ -z "$found" ]'
  for bad in "north,d2:is a defender's id" "north,north:is given twice" "north east:is not an id" \
             "logger:is reserved for another identity"; do
    "$SRC/tools/security/make-keys.sh" "$tmp/bad_ids" --attacker-ids "${bad%%:*}" > "$tmp/out" 2>&1; rc=$?
    check "--attacker-ids '${bad%%:*}' is refused: ${bad#*:} (rc $rc)" '[ $rc -eq 2 ] && grep -q -- "${bad#*:}" "$tmp/out" && [ ! -e "$tmp/bad_ids/identity_ca.pem" ]'
  done
  ;;
list_counts)
  # herd_logger list on an empty domain: its own reader of the world state is not counted. The
  # control, that such a window sees an endpoint that is there: the list beside another logger (an
  # echo of the world state), in windows of 2, 4.. s until it shows it (30 s at most; with a
  # keystore the handshake comes first); it counts that logger's participant and reader only.
  for kind in plain secured; do
    if [ $kind = plain ]; then domain=182; flags=(); else domain=183; flags=(--security "$keys"); fi
    timeout 30 "$BIN/herd_logger" list --domain $domain --duration 2 "${flags[@]}" > "$tmp/list_$kind" 2>&1
    check "$kind: the empty domain's list shows the four topics at 0 writers, 0 readers" \
      '[ "$(grep -c "^  herding/.*  0 writers, 0 readers$" "$tmp/list_$kind")" -eq 4 ] && grep -q "^participants (0)" "$tmp/list_$kind"'
    start "$BIN/herd_logger" echo world_state --domain $domain "${flags[@]}" > /dev/null
    echo_pid=${pids[-1]}
    beside='grep -q "^participants (1)" "$tmp/beside_$kind" && grep -q "^  herding/world_state .*  0 writers, 1 readers$" "$tmp/beside_$kind"'
    until_seen "$tmp/beside_$kind" 2 30 "$beside" timeout 60 "$BIN/herd_logger" list --domain $domain --duration @W@ "${flags[@]}"
    check "$kind: control: beside another logger the list counts its participant and its reader of the world state, its own left out (a $window s window)" \
      "$beside"' && [ "$(grep -c "^  herding/.*  0 writers, 0 readers$" "$tmp/beside_$kind")" -eq 3 ]'
    kill -TERM "$echo_pid"; wait "$echo_pid"
  done
  [ $fails -eq 0 ] || cat "$tmp/list_plain" "$tmp/list_secured" "$tmp"/beside_*
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
finish
