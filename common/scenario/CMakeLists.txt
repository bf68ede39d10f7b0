# herding_scenario: a scenario's data (areas, obstacles, agents, parameters) and its agents' ids.
add_library(herding_scenario STATIC scenario.cpp)
target_link_libraries(herding_scenario PUBLIC herding_math PRIVATE herding_warnings)
