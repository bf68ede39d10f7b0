# herding_sim: the world's step, team assignment, the agents' decisions, the embedded simulator
# and the safety metrics.
add_library(herding_sim STATIC
  world.cpp
  agent_dynamics.cpp
  sensing.cpp
  safety_metrics.cpp
  team_assignment.cpp
  agent_brains.cpp
  embedded_simulator.cpp
)
target_link_libraries(herding_sim PUBLIC herding_control PRIVATE herding_warnings)
