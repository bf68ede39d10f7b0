# The pure herding library, one static library per folder, each linking only the folders below it
# (tests/layering_test.sh checks the includes):
#   math <- scenario <- herding <- sim <- io <- protocol
# No middleware header may be included here. herding_core is all of it, for nodes, tools and tests.
add_subdirectory(math)
add_subdirectory(scenario)
add_subdirectory(herding)
add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(protocol)

add_library(herding_core INTERFACE)
target_link_libraries(herding_core INTERFACE herding_math herding_scenario herding_control herding_sim herding_io herding_protocol)
