# herding_sim: the world's step, team assignment, the agents' decisions, the embedded simulator,
# the safety metrics and a run's output folder.
add_library(herding_sim STATIC
  world.cpp
  safety_metrics.cpp
  team_assignment.cpp
  agent_brains.cpp
  embedded_simulator.cpp
  run_output.cpp
)
target_link_libraries(herding_sim PUBLIC herding_scenario PRIVATE nlohmann_json::nlohmann_json herding_warnings)
