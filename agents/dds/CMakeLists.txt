# herding_dds: the DDS adapters: RAII entities, wire <-> plain translators, security files and the
# roster, shared memory, writer partitions, the handshake watch. Nodes and tools build on it.
add_library(herding_dds STATIC
  dds_entities.cpp
  translators.cpp
  shared_memory.cpp
  security_files.cpp
  roster.cpp
  writer_partitions.cpp
  handshake_watch.cpp
)
target_include_directories(herding_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_dds PUBLIC herding_core herding_idl PRIVATE OpenSSL::Crypto herding_warnings)

# Fast DDS 2.9.0-2.9.1 lack eProsima/Fast-DDS PR 3362: two SecurityManager functions race, and
# secured handshakes get stuck (docs/security.md). herding_fastdds_race_fix puts a locking copy of
# them into each executable that links it: an OBJECT library, as nothing references its symbols
# (a static library's member would be left out), with the dynamic list that exports them so the
# library binds to them (GNU ld exports them anyway, as the library exports its own; the list
# says so for any linker). For other versions it is empty and the rest of the build does not care.
if(fastrtps_VERSION VERSION_GREATER_EQUAL 2.9.0 AND fastrtps_VERSION VERSION_LESS 2.9.2)
  message(STATUS "Fast DDS ${fastrtps_VERSION}: SecurityManager race fix linked into the DDS executables")
  add_library(herding_fastdds_race_fix OBJECT fastdds_race_fix.cpp)
  target_link_libraries(herding_fastdds_race_fix PRIVATE fastrtps herding_warnings PUBLIC ${CMAKE_DL_LIBS})
  target_link_options(herding_fastdds_race_fix INTERFACE
    "LINKER:--dynamic-list=${CMAKE_CURRENT_SOURCE_DIR}/fastdds_race_fix.list")
else()
  add_library(herding_fastdds_race_fix INTERFACE)
endif()
