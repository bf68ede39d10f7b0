# herding_protocol: the run protocol's messages and state machines (world roles, agents), the
# dispatch (outbox) and the allowances for the middleware.
add_library(herding_protocol STATIC
  protocol_messages.cpp
  takeover_rule.cpp
  world_run_copy.cpp
  world_primary.cpp
  world_standby.cpp
  world_protocol.cpp
  agent_protocol.cpp
  state_read_gate.cpp
  participant_renewal.cpp
  run_events.cpp
)
target_link_libraries(herding_protocol PUBLIC herding_io PRIVATE herding_warnings)
