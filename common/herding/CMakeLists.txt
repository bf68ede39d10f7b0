# herding_control: the paper's fields and controllers, one agent at a time, the model they share
# (derived from a scenario) and the paper's conditions on a scenario.
add_library(herding_control STATIC
  obstacle_model.cpp
  formation_field.cpp
  attacker_controller.cpp
  arc_formation.cpp
  attacker_groups.cpp
  finite_time_control.cpp
  defender_controller.cpp
  dynamics_governor.cpp
  herding_model.cpp
  scenario_checks.cpp
)
target_link_libraries(herding_control PUBLIC herding_scenario PRIVATE herding_warnings)
