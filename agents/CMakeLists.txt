# The executables: thin mains over herding_nodes. The adapters are in dds/, the nodes in nodes/.
add_subdirectory(dds)
add_subdirectory(nodes)

foreach(tool herd_world herd_attacker herd_defender herd_launch)
  add_executable(${tool} ${tool}_main.cpp)
  target_link_libraries(${tool} PRIVATE herding_nodes CLI11::CLI11 herding_warnings)
endforeach()

# Every executable that may make a secured participant (herd_launch only starts processes).
foreach(tool herd_world herd_attacker herd_defender)
  target_link_libraries(${tool} PRIVATE herding_fastdds_race_fix)
endforeach()
