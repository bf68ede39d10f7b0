# herding_scenario: scenarios, their YAML, their checks, and the model derived from one.
add_library(herding_scenario STATIC
  scenario.cpp
  scenario_loader.cpp
  herding_model.cpp
  random_scenario.cpp
)
target_link_libraries(herding_scenario PUBLIC herding_control PRIVATE yaml-cpp herding_warnings)
