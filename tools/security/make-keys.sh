#!/usr/bin/env bash
# Makes a DDS Security keystore for one herding team (docs/security.md):
#   DIR/identity_ca.pem, DIR/permissions_ca.pem   the two CA certificates every process trusts
#   DIR/governance.p7s                             discovery, liveliness and every topic encrypted
#   DIR/<id>/cert.pem, key.pem, permissions.p7s    one identity per process: world, attacker (or
#                                                  a1..aM), d1..dN, logger (and standby)
#   DIR/roster.txt                                 which opaque token is whose: the only place
#   DIR/private/                                   the CA keys: keep them off the robots
# What travels in clear during a secured run's handshakes (certificate subjects, permissions) names
# tokens only: each identity's token is its certificate's CN, its participant name and the
# partition it writes in, and only the roster maps tokens to ids (docs/security.md).
# Every document is signed (S/MIME) by the permissions CA. Needs only openssl.
set -euo pipefail
usage() {
  cat <<'TXT'
usage: tools/security/make-keys.sh DIR [--defenders N] [--attackers M | --attacker-ids A,B,..] [--standby] [--days D] [--domains MIN-MAX]
  DIR            keystore folder (made if missing; an existing keystore is refused)
  --defenders N  identities d1..dN (default 3)
  --attackers M  identities a1..aM instead of the one identity 'attacker' (default: attacker)
  --attacker-ids A,B,..  identities named as the scenario's attackers: ids (e.g. north,east)
  --standby      an identity for a standby world (herd_world --standby), with the world's rights
  --days D       certificates and permissions valid for D days from now (default 3650)
  --domains A-B  DDS domain ids the governance and permissions cover (default 0-232)
Then run any executable with --security DIR; each loads DIR/<its id>/.
TXT
}
[ $# -ge 1 ] || { usage >&2; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
dir="$1"; shift
defenders=3; attackers=""; attacker_ids=""; days=3650; domains="0-232"; standby=()
while [ $# -gt 0 ]; do
  case "$1" in
    --defenders) defenders="${2:-}"; shift 2 ;;
    --attackers) attackers="${2:-}"; shift 2 ;;
    --attacker-ids) attacker_ids="${2:-}"; [ -n "$attacker_ids" ] || { echo "make-keys.sh: --attacker-ids needs a list of ids (north,east)" >&2; exit 2; }; shift 2 ;;
    --standby) standby=(standby); shift ;;
    --days) days="${2:-}"; shift 2 ;;
    --domains) domains="${2:-}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "make-keys.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ "$defenders" =~ ^[0-9]+$ ]] && [ "$defenders" -ge 1 ] || { echo "make-keys.sh: --defenders must be a positive integer, not '$defenders'" >&2; exit 2; }
[ -z "$attackers" ] || { [[ "$attackers" =~ ^[0-9]+$ ]] && [ "$attackers" -ge 1 ]; } || { echo "make-keys.sh: --attackers must be a positive integer, not '$attackers'" >&2; exit 2; }
[ -z "$attackers" ] || [ -z "$attacker_ids" ] || { echo "make-keys.sh: --attackers and --attacker-ids are both given; use one" >&2; exit 2; }
named_attackers=()
if [ -n "$attacker_ids" ]; then
  IFS=',' read -r -a named_attackers <<< "$attacker_ids"
  declare -A seen_id
  for id in "${named_attackers[@]}"; do
    # What a scenario allows (1-32 letters, digits, _ or -, never a defender's dN), and never the
    # name of a non-agent identity.
    [[ "$id" =~ ^[A-Za-z0-9_-]{1,32}$ ]] || { echo "make-keys.sh: --attacker-ids: '$id' is not an id (1-32 letters, digits, _ or -)" >&2; exit 2; }
    [[ "$id" =~ ^d[0-9]+$ ]] && { echo "make-keys.sh: --attacker-ids: '$id' is a defender's id" >&2; exit 2; }
    case "$id" in world|standby|logger|private) echo "make-keys.sh: --attacker-ids: '$id' is reserved for another identity" >&2; exit 2 ;; esac
    [ -z "${seen_id[$id]:-}" ] || { echo "make-keys.sh: --attacker-ids: '$id' is given twice" >&2; exit 2; }
    seen_id[$id]=1
  done
fi
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || { echo "make-keys.sh: --days must be a positive integer, not '$days'" >&2; exit 2; }
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "make-keys.sh: --domains must look like 0-232, not '$domains'" >&2; exit 2; }
dmin="${BASH_REMATCH[1]}"; dmax="${BASH_REMATCH[2]}"
command -v openssl > /dev/null || { echo "make-keys.sh: openssl is not installed (tools/setup.sh installs it)" >&2; exit 2; }
if [ -e "$dir/identity_ca.pem" ]; then
  echo "make-keys.sh: $dir already holds a keystore; remove it or pick another folder" >&2; exit 2
fi
mkdir -p "$dir/private"
chmod 700 "$dir/private"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT

# Elliptic-curve keys (P-256): what the PKI-DH plugin signs its handshake with.
newkey() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2> /dev/null; chmod 600 "$1"; }
make_ca() {  # name, common name
  newkey "$dir/private/$1.key.pem"
  openssl req -x509 -new -key "$dir/private/$1.key.pem" -sha256 -days "$days" \
    -subj "/O=herding defense/CN=$2" -out "$dir/$1.pem" 2> /dev/null
}
make_ca identity_ca "herding identity CA"
make_ca permissions_ca "herding permissions CA"

sign() {  # xml in, p7s out: S/MIME signed by the permissions CA, as the access-control plugin needs
  openssl smime -sign -in "$1" -text -out "$2" -signer "$dir/permissions_ca.pem" \
    -inkey "$dir/private/permissions_ca.key.pem" 2> /dev/null
}

cat > "$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- Herding defense: only authenticated participants join; every RTPS message (discovery,
     liveliness and every topic's samples in it) is encrypted once as a whole (AES-GCM), not again
     per submessage and per payload, which hides nothing more between peers with no relay
     (docs/security.md, "Protection kinds"); reads and writes are checked against each
     permissions file. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$dir/governance.xml" "$dir/governance.p7s"

not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
# Topic names as fnmatch patterns (what the plugin matches them with): "[w]orld_state" is exactly
# herding/world_state, without spelling a role in a document every handshake sends in clear.
topic_pattern() { case "$1" in world_state) echo '[w]orld_state' ;; *) echo "$1" ;; esac; }
topics() { for t in "$@"; do printf '<topic>herding/%s</topic>' "$(topic_pattern "$t")"; done; }
partitions() { printf '<partitions>'; for p in "$@"; do printf '<partition>%s</partition>' "$p"; done; printf '</partitions>'; }

# Every identity gets an opaque token: its certificate's CN, its participant name and, for an agent,
# the partition it writes in. The roster alone says whose token is whose.
agent_ids=()
if [ ${#named_attackers[@]} -gt 0 ]; then agent_ids+=("${named_attackers[@]}")
elif [ -z "$attackers" ]; then agent_ids+=(attacker)
else for k in $(seq 1 "$attackers"); do agent_ids+=("a$k"); done; fi
for j in $(seq 1 "$defenders"); do agent_ids+=("d$j"); done
ids=(world "${standby[@]}" "${agent_ids[@]}" logger)
declare -A token
for id in "${ids[@]}"; do
  while :; do
    t=$(openssl rand -hex 8)
    [[ "$t" =~ ^[ad][0-9]+$ ]] && continue  # never one that reads like an id (d0123...)
    for other in "${token[@]}"; do [ "$other" = "$t" ] && continue 2; done
    break
  done
  token[$id]=$t
done
# The world's grant lists every agent's partition: sorted tokens, so the order says nothing of roles.
agent_partitions=($(for id in "${agent_ids[@]}"; do echo "${token[$id]}"; done | sort))

# Who may do what (docs/security.md): the worlds (the world, a standby) alone write the scenario and
# the world state, read every agent's commands and each other's states; an agent writes commands
# and diagnostics only in its own partition; the logger reads everything, writes nothing.
rules_for() {
  case "$1" in
    world|standby)
      printf '<publish><topics>%s</topics></publish>' "$(topics scenario world_state)"
      printf '<subscribe><topics>%s</topics></subscribe>' "$(topics scenario world_state)"
      printf '<subscribe><topics>%s</topics>%s</subscribe>' "$(topics command)" "$(partitions "${agent_partitions[@]}")"
      ;;
    logger)
      printf '<subscribe><topics>%s</topics></subscribe>' "$(topics scenario world_state)"
      printf '<subscribe><topics>%s</topics>%s</subscribe>' "$(topics command diagnostics)" "$(partitions '*')"
      ;;
    *)
      printf '<publish><topics>%s</topics>%s</publish>' "$(topics command diagnostics)" "$(partitions "${token[$1]}")"
      printf '<subscribe><topics>%s</topics></subscribe>' "$(topics scenario world_state)"
      ;;
  esac
}
{
  echo "# Which identity plays which role: the only place the tokens below are tied to ids."
  echo "# Each token is that identity's certificate CN, participant name and (agents) partition."
  echo "# Format: <id> <token>, one identity a line. Keep it with the keystore; it never goes on the wire."
  for id in "${ids[@]}"; do echo "$id ${token[$id]}"; done
} > "$dir/roster.txt"
# In random order: certificates issued a second apart must not say which came first (world, ...).
for id in $(printf '%s\n' "${ids[@]}" | shuf); do
  t="${token[$id]}"
  mkdir -p "$dir/$id"
  newkey "$dir/$id/key.pem"
  openssl req -new -key "$dir/$id/key.pem" -subj "/CN=$t" -out "$work/$t.csr" 2> /dev/null
  openssl x509 -req -in "$work/$t.csr" -CA "$dir/identity_ca.pem" -CAkey "$dir/private/identity_ca.key.pem" \
    -set_serial "0x$(openssl rand -hex 8)" -sha256 -days "$days" -out "$dir/$id/cert.pem" 2> /dev/null
  cat > "$dir/$id/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$t">
      <subject_name>CN=$t</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
        $(rules_for "$id")
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$dir/$id/permissions.xml" "$dir/$id/permissions.p7s"
done
echo "make-keys.sh: keystore in $dir for world, ${standby[*]:+standby, }${agent_ids[*]}, logger (valid $days days, domains $dmin-$dmax; roster in $dir/roster.txt)"
