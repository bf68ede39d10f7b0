# herding_nodes: the world and agent nodes (the core's protocols wired to the adapters), the
# agents' shared main, and what every executable's main uses (signals, common options).
add_library(herding_nodes STATIC
  world_node.cpp
  node_clock.cpp
  agent_node.cpp
  herd_agent_main.cpp
  launch_plan.cpp
  event_log.cpp
  process_signals.cpp
  cli_options.cpp
  process_priority.cpp
)
target_link_libraries(herding_nodes PUBLIC herding_dds PRIVATE CLI11::CLI11 herding_warnings)
