#!/usr/bin/env bash
# Several hosts on one machine: one network namespace per process (world, attacker, d1..d3),
# joined by a bridge in a hub namespace, UDP only (docker/fastdds_udp.xml). Checks that the
# paper scenario gives the same trajectory as herd_sim, byte for byte:
#   multicast          multicast discovery, and the world state sent once a step to all agents
#   discovery_server   multicast off on every link, a `fastdds discovery` server in its own host
#   loss10 / loss30    multicast discovery, 10% / 30% of packets dropped on every host (iptables)
#   standby_partition  a standby world in a host of its own; the two worlds cannot reach each other
#                      for 2 s mid-run (iptables), then can again: no takeover, one writer, the run
#                      herd_sim's
#   standby_kill       the same standby; kill -9 of the primary: the standby ends the run, herd_sim's
# Usage: netns_test.sh CASE BUILD_DIR SOURCE_DIR [REPEATS]. Needs root; namespaces are removed on
# any exit. REPEATS (standby cases, default 1; not in CTest): the case that many times on the same
# hosts, each a fresh run; the logs of a failed run are kept in $HERDING_KEEP_LOGS/run_K if set.
set -u
case_name="$1"; BUILD="$2"; SRC="$3"; repeats="${4:-1}"
BIN="$BUILD/bin"
tmp=$(mktemp -d)
if [ "$(id -u)" -ne 0 ] || ! command -v ip > /dev/null; then echo "needs root and iproute2"; exit 77; fi
tag="hd$$"
hosts=(world attacker d1 d2 d3 ds standby)
declare -A index=([world]=10 [attacker]=11 [d1]=12 [d2]=13 [d3]=14 [ds]=100 [standby]=15)
subnet="10.251.$(( $$ % 200 + 20 ))"
cleanup() {
  for h in "${hosts[@]}"; do
    for p in $(ip netns pids "${tag}_$h" 2>/dev/null); do kill -TERM "$p" 2>/dev/null; done
  done
  sleep 0.5
  for h in "${hosts[@]}" hub; do
    for p in $(ip netns pids "${tag}_$h" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
    ip netns del "${tag}_$h" 2>/dev/null
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
source "$(dirname "${BASH_SOURCE[0]}")/events.sh"
die() { echo "FAIL: $1"; exit 1; }

ip netns add "${tag}_hub" || die "cannot create a network namespace"
ip -n "${tag}_hub" link add br0 type bridge
ip -n "${tag}_hub" link set br0 up
for h in "${hosts[@]}"; do
  ns="${tag}_$h"; i=${index[$h]}
  ip netns add "$ns"
  ip link add "${tag}h$i" type veth peer name "${tag}b$i"
  ip link set "${tag}h$i" netns "$ns"
  ip link set "${tag}b$i" netns "${tag}_hub"
  ip -n "$ns" link set "${tag}h$i" name eth0
  ip -n "$ns" addr add "$subnet.$i/24" dev eth0
  ip -n "$ns" link set lo up
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0
  ip -n "${tag}_hub" link set "${tag}b$i" master br0
  ip -n "${tag}_hub" link set "${tag}b$i" up
done

scenario="$SRC/scenarios/paper.yaml"
discovery_env=()
agent_flags=()
world_flags=()
case "$case_name" in
  multicast) ;;
  discovery_server)
    # No multicast on this network: every host drops it both ways.
    command -v iptables > /dev/null || die "iptables is not installed (tools/setup.sh installs it)"
    for h in "${hosts[@]}"; do
      ip netns exec "${tag}_$h" iptables -A OUTPUT -d 224.0.0.0/4 -j DROP || die "iptables cannot filter here"
      ip netns exec "${tag}_$h" iptables -A INPUT -d 224.0.0.0/4 -j DROP
    done
    ip netns exec "${tag}_ds" fastdds discovery -i 0 -l "$subnet.100" -p 11811 > "$tmp/ds.log" 2>&1 &
    discovery_env=(ROS_DISCOVERY_SERVER="$subnet.100:11811")  # clients retry until it answers
    ;;
  loss10|loss30)
    p=0.1; [ "$case_name" = loss30 ] && p=0.3
    command -v iptables > /dev/null || die "iptables is not installed (tools/setup.sh installs it)"
    for h in world attacker d1 d2 d3; do
      ip netns exec "${tag}_$h" iptables -A INPUT -i eth0 -m statistic --mode random --probability $p -j DROP \
        || die "iptables cannot drop packets here"
    done
    # A short run: every lost packet costs a repair round trip of a lockstep step. Under heavy
    # loss a live process can stay unheard for longer than the default 0.75 s: allow 5 s.
    sed "s/^duration: .*/duration: 5/" "$SRC/scenarios/paper.yaml" > "$tmp/short.yaml"
    scenario="$tmp/short.yaml"
    agent_flags=(--world-timeout 5)
    world_flags=(--agent-timeout 5)
    ;;
  standby_partition|standby_kill) ;;
  *) echo "unknown case $case_name"; exit 2 ;;
esac

run_in() {  # host, command...: runs a project process in its host, UDP only
  local h="$1"; shift
  ip netns exec "${tag}_$h" env FASTRTPS_DEFAULT_PROFILES_FILE="$SRC/docker/fastdds_udp.xml" "${discovery_env[@]}" "$@"
}
"$BIN/herd_sim" "$scenario" --out "$tmp/sim" > /dev/null
run_once() {  # starts every agent in its host, then the world; leaves its logs in $tmp
  rm -rf "$tmp/dist"
  local agents=()
  run_in attacker "$BIN/herd_attacker" --domain 3 --join-timeout 60 "${agent_flags[@]}" > "$tmp/attacker.log" 2>&1 &
  agents+=($!)
  for j in 1 2 3; do
    run_in d$j "$BIN/herd_defender" --id d$j --domain 3 --join-timeout 60 "${agent_flags[@]}" > "$tmp/d$j.log" 2>&1 &
    agents+=($!)
  done
  start=$(date +%s%N)
  run_in world timeout 600 "$BIN/herd_world" "$scenario" --domain 3 --out "$tmp/dist" --join-timeout 60 \
    --command-timeout 60 --log-json "$tmp/events" "${world_flags[@]}" > "$tmp/world.log" 2>&1; rc=$?
  secs=$(awk -v a="$start" -v b="$(date +%s%N)" 'BEGIN{printf "%.1f", (b-a)/1e9}')
  for _ in $(seq 100); do  # the agents see FINISHED and leave
    local running=0; for p in "${agents[@]}"; do kill -0 "$p" 2>/dev/null && running=1; done
    [ $running -eq 0 ] && break; sleep 0.1
  done
  for h in attacker d1 d2 d3; do
    for p in $(ip netns pids "${tag}_$h" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
  done
  wait "${agents[@]}" 2> /dev/null
}
standby_once() {  # run K of REPEATS: standby, agents and primary in hosts of their own
  local k="$1"
  rm -rf "$tmp/dist" "$tmp/standby" "$tmp/standby_events"
  run_in standby "$BIN/herd_world" "$scenario" --standby --domain 3 --out "$tmp/standby" --join-timeout 60 \
    --log-json "$tmp/standby_events" > "$tmp/standby.log" 2>&1 &
  standby=$!
  agents=()
  # As `herd_launch --standby --print` has it: agents give a world 1.5 s more (a standby needs
  # it), the primary starts only once the standby reads its states (--wait-readers: 4 agents and
  # the standby), so the standby's copy of the run has every step.
  run_in attacker "$BIN/herd_attacker" --domain 3 --join-timeout 60 --world-timeout 1.5 > "$tmp/attacker.log" 2>&1 & agents+=($!)
  for j in 1 2 3; do
    run_in d$j "$BIN/herd_defender" --id d$j --domain 3 --join-timeout 60 --world-timeout 1.5 > "$tmp/d$j.log" 2>&1 & agents+=($!)
  done
  run_in world "$BIN/herd_world" "$scenario" --domain 3 --out "$tmp/dist" --join-timeout 60 --wait-readers 5 \
    > "$tmp/world.log" 2>&1 &
  world=$!
  local before=$fails
  if ! wait_size "$tmp/dist/trajectory.csv" 440000; then
    check "precondition: the run reached step 1,200 within 120 s" false
  elif [ "$case_name" = standby_partition ]; then
    # Both ways, on the standby's host: it neither hears the primary nor is heard by it.
    ip netns exec "${tag}_standby" iptables -A INPUT -s "$subnet.${index[world]}" -j DROP
    ip netns exec "${tag}_standby" iptables -A OUTPUT -d "$subnet.${index[world]}" -j DROP
    sleep 2  # the fault itself: two seconds of partition
    ip netns exec "${tag}_standby" iptables -F
    wait "$world"; rc=$?
    wait "$standby"; src=$?
    check "the primary ends the run (rc $rc)" '[ $rc -eq 0 ]'
    check "no takeover: summary.json says world_takeovers [] and the standby never wrote" \
      'grep -q "\"world_takeovers\": \[\]" "$tmp/dist/summary.json" && ! has_event "$tmp/standby_events" primary_silent'
    check "the standby followed to the end with the run's code (rc $src)" '[ $src -eq 0 ] && has_event "$tmp/standby_events" standby_leaves'
    check "trajectory.csv across hosts equals herd_sim's, byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
  else
    for p in $(ip netns pids "${tag}_world" 2>/dev/null); do kill -9 "$p"; done
    wait "$standby"; rc=$?
    check "the standby in its own host ends the run (rc $rc)" '[ $rc -eq 0 ] && has_event "$tmp/standby_events" primary_silent'
    check "its trajectory.csv equals herd_sim's, byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/standby/trajectory.csv"'
    check "one takeover in its summary.json" 'grep -q "\"wall_s\"" "$tmp/standby/summary.json"'
    echo "  run $k: $(tr -d '\n ' < "$tmp/standby/summary.json" 2>/dev/null | grep -o '"world_takeovers":\[[^]]*\]')"
  fi
  for h in world standby attacker d1 d2 d3; do
    for p in $(ip netns pids "${tag}_$h" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
  done
  for p in "${agents[@]}" "$world" "$standby"; do wait "$p" 2>/dev/null; done
  grep -h "takes the run over\|stepping down\|standby leaves\|differed\|missed\|following from step\|lost" \
    "$tmp/standby.log" "$tmp/world.log" | sed "s/^/  run $k: /"
  if [ $fails -gt $before ] && [ -n "${HERDING_KEEP_LOGS:-}" ]; then
    mkdir -p "$HERDING_KEEP_LOGS/run_$k" && cp -r "$tmp"/*.log "$tmp/standby" "$tmp/dist" "$HERDING_KEEP_LOGS/run_$k/" 2>/dev/null
  fi
}
if [ "${case_name#standby}" != "$case_name" ]; then
  command -v iptables > /dev/null || die "iptables is not installed (tools/setup.sh installs it)"
  wait_size() { local t0=$SECONDS; while [ "$(stat -c %s "$1" 2>/dev/null || echo 0)" -lt "$2" ]; do
    [ $((SECONDS - t0)) -gt 120 ] && return 1; sleep 0.05; done; }
  for k in $(seq "$repeats"); do standby_once "$k"; done
  finish
fi
udp_out() { ip netns exec "${tag}_$1" awk '/^Udp:/ && $2 ~ /^[0-9]/ {print $5}' /proc/net/snmp; }
sent_before=$(udp_out world)
run_once
sent=$(( $(udp_out world) - sent_before ))
steps=$(grep -o '[0-9]* steps in' "$tmp/world.log" | tail -1 | cut -d' ' -f1)
check "the world in its own host exits like herd_sim (rc $rc)" '[ $rc -eq 0 ] || [ $rc -eq 1 ]'
if [ "$case_name" = multicast ]; then
  # One send per state (a reader multicast locator, docs/architecture.md "Topics and QoS"): over
  # unicast the world's host sends each state to each of the 4 agents, 4 datagrams a step and
  # more with acknowledgments (4.4 measured); one send a step and the rest comes to 2.3.
  check "one send per state: the world's host sent under 3 UDP datagrams a step ($sent for ${steps:-?} steps)" \
    '[ -n "$steps" ] && [ "$sent" -lt $((3 * steps)) ]'
fi
check "trajectory.csv across hosts equals herd_sim's, byte for byte" 'cmp -s "$tmp/sim/trajectory.csv" "$tmp/dist/trajectory.csv"'
check "no agent was lost" '! has_event "$tmp/events" agent_lost'
echo "  $case_name: $(grep -o '[0-9]* steps in [0-9.]* s ([0-9.]* steps/s)' "$tmp/world.log"); wall ${secs} s with discovery"
[ $fails -eq 0 ] || for h in world attacker d1 d2 d3; do echo "--- $h.log (last lines)"; tail -6 "$tmp/$h.log"; done
finish
