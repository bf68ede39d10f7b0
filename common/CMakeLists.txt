# The pure herding library, one static library per folder, each linking only the folders below it:
#   math <- herding <- scenario <- sim <- protocol
# No middleware header may be included here. herding_core is all of it, for nodes, tools and tests.
add_subdirectory(math)
add_subdirectory(herding)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(protocol)

add_library(herding_core INTERFACE)
target_link_libraries(herding_core INTERFACE herding_math herding_control herding_scenario herding_sim herding_protocol)
