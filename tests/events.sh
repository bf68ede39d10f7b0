# Run events (--log-json FILE, docs/architecture.md "Events"): the keys come in a fixed order, so
# a line's pattern is a plain substring. EVENT [AGENT [PROCESS]]; "" for any.
event_pattern() {
  local p="\"event\":\"$1\""
  [ -n "${2:-}" ] && p="$p,\"agent\":\"$2\""
  [ -n "${3:-}" ] && p="\"process\":\"$3\",$p"
  echo "$p"
}
has_event() { grep -q -- "$(event_pattern "$2" "${3:-}" "${4:-}")" "$1" 2>/dev/null; }  # FILE EVENT [AGENT [PROCESS]]
count_events() { grep -c -- "$(event_pattern "$2" "${3:-}" "${4:-}")" "$1" 2>/dev/null; }  # FILE EVENT [AGENT [PROCESS]]
