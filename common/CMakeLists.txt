# herding_core: the pure herding library. No middleware header may be included here.
add_library(herding_core
  angles.cpp
  blending.cpp
  neighbour_grid.cpp
  super_ellipse.cpp
  obstacle_model.cpp
  formation_field.cpp
  attacker_controller.cpp
  arc_formation.cpp
  finite_time_control.cpp
  defender_controller.cpp
  min_cost_assignment.cpp
  team_assignment.cpp
  agent_brains.cpp
  safety_metrics.cpp
  scenario.cpp
  scenario_loader.cpp
  herding_model.cpp
  world.cpp
  embedded_simulator.cpp
  protocol_messages.cpp
  takeover_rule.cpp
  world_run_copy.cpp
  world_primary.cpp
  world_standby.cpp
  world_protocol.cpp
  agent_protocol.cpp
  state_read_gate.cpp
  participant_renewal.cpp
  random_scenario.cpp
  run_output.cpp
)
target_include_directories(herding_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(herding_core PUBLIC cxx_std_17)
target_link_libraries(herding_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json herding_warnings)
