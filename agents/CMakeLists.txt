# herding_dds: DDS adapters (RAII entities, translators) and the world/agent nodes.
add_library(herding_dds STATIC
  dds_entities.cpp
  translators.cpp
  world_node.cpp
  agent_node.cpp
  process_signals.cpp
  shared_memory.cpp
  security_files.cpp
  roster.cpp
  writer_partitions.cpp
  handshake_watch.cpp
  herd_agent_main.cpp
  cli_options.cpp
)
target_include_directories(herding_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_dds PUBLIC herding_core herding_idl PRIVATE CLI11::CLI11 OpenSSL::Crypto herding_warnings)

foreach(tool herd_world herd_attacker herd_defender herd_launch)
  add_executable(${tool} ${tool}_main.cpp)
  target_link_libraries(${tool} PRIVATE herding_dds CLI11::CLI11 herding_warnings)
endforeach()
