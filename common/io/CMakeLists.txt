# herding_io: scenarios as YAML (read with every check, written back), random feasible scenarios,
# and a run's output folder.
add_library(herding_io STATIC
  scenario_loader.cpp
  random_scenario.cpp
  run_output.cpp
)
target_link_libraries(herding_io PUBLIC herding_sim PRIVATE yaml-cpp nlohmann_json::nlohmann_json herding_warnings)
