find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per core unit; each sees the source tree for scenarios and test data.
function(herding_core_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE herding_core GTest::gtest_main herding_warnings)
  target_compile_definitions(${name} PRIVATE HERDING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

herding_core_test(blending_test)
herding_core_test(neighbour_grid_test)
herding_core_test(super_ellipse_test)
herding_core_test(formation_field_test)
herding_core_test(attacker_controller_test)
herding_core_test(arc_formation_test)
herding_core_test(finite_time_control_test)
herding_core_test(scenario_loader_test)
herding_core_test(scenario_test)
herding_core_test(world_test)
herding_core_test(agent_dynamics_test)
herding_core_test(sensing_test)
herding_core_test(dynamics_governor_test)
herding_core_test(safety_metrics_test)
herding_core_test(defender_controller_test)
herding_core_test(min_cost_assignment_test)
herding_core_test(team_assignment_test)
herding_core_test(attacker_groups_test)
herding_core_test(random_scenario_test)
herding_core_test(protocol_messages_test)
herding_core_test(world_protocol_test)
herding_core_test(world_run_copy_test)
herding_core_test(world_roles_test)
herding_core_test(agent_protocol_test)
herding_core_test(state_read_gate_test)
herding_core_test(outbox_test)
herding_core_test(takeover_rule_test)
herding_core_test(participant_renewal_test)
herding_core_test(run_events_test)

# The run protocol over a simulated network: 2,048 seeds in 8 shards (and again on a well-behaved
# middleware), 512 with two attackers, 20 whole runs; protocol_sim_replay replays one seed.
add_library(protocol_sim STATIC
  protocol_simulator.cpp protocol_plans.cpp protocol_properties.cpp protocol_sim_runner.cpp)
target_link_libraries(protocol_sim PUBLIC herding_core PRIVATE herding_warnings)
target_compile_definitions(protocol_sim PRIVATE HERDING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(protocol_sim_test protocol_sim_test.cpp)
target_link_libraries(protocol_sim_test PRIVATE protocol_sim GTest::gtest_main herding_warnings)
set_target_properties(protocol_sim_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(protocol_sim_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_executable(protocol_sim_replay protocol_sim_replay_main.cpp)
target_link_libraries(protocol_sim_replay PRIVATE protocol_sim herding_warnings)
set_target_properties(protocol_sim_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

add_test(NAME cli_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})

# cppcheck and clang-format (.clang-format) over the project's own C++ (tools/lint.sh).
add_test(NAME lint_test COMMAND ${PROJECT_SOURCE_DIR}/tools/lint.sh ${PROJECT_SOURCE_DIR})

# The layers of docs/architecture.md on the includes; the core includes no middleware header.
add_test(NAME layering_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${PROJECT_SOURCE_DIR})

# Units of the DDS layers that make no DDS traffic: the keystore's roster, the wire <-> plain
# translators (agents/dds), the nodes' clock and nonces and herd_launch's process plan
# (agents/nodes). herding_unit_test(NAME LIBRARY) as herding_core_test, over LIBRARY.
function(herding_unit_test name library)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest_main herding_warnings)
  target_compile_definitions(${name} PRIVATE HERDING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
herding_unit_test(roster_test herding_dds)
herding_unit_test(translators_test herding_dds)
herding_unit_test(node_clock_test herding_nodes)
herding_unit_test(launch_plan_test herding_nodes)
herding_unit_test(process_priority_test herding_nodes)
herding_unit_test(event_log_test herding_nodes)

# Distributed runs over DDS on loopback; every test uses its own domain ids (see the script).
add_executable(hostile_agent hostile_agent_main.cpp)
target_link_libraries(hostile_agent PRIVATE herding_dds herding_warnings)
set_target_properties(hostile_agent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_executable(intruder intruder_main.cpp)
target_link_libraries(intruder PRIVATE herding_dds herding_fastdds_race_fix herding_warnings)  # secured
set_target_properties(intruder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

foreach(case launch_matches_sim dynamics_and_sensing_match_sim by_hand_matches_sim ids several_attackers join_timeout no_world silent_agent
             realtime interrupt hostile_commands print)
  add_test(NAME distributed_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/distributed_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(distributed_${case} PROPERTIES TIMEOUT 180 LABELS dds)
endforeach()

add_executable(scene_test scene_test.cpp)
target_link_libraries(scene_test PRIVATE herding_scene nlohmann_json::nlohmann_json GTest::gtest_main herding_warnings)
target_compile_definitions(scene_test PRIVATE HERDING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(scene_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(scene_test DISCOVERY_TIMEOUT 60)

add_executable(run_export_test run_export_test.cpp)
target_link_libraries(run_export_test PRIVATE herding_run_export GTest::gtest_main herding_warnings)
target_compile_definitions(run_export_test PRIVATE HERDING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(run_export_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(run_export_test DISCOVERY_TIMEOUT 60)

add_executable(step_coverage_test step_coverage_test.cpp)
target_link_libraries(step_coverage_test PRIVATE herding_run_export GTest::gtest_main herding_warnings)
set_target_properties(step_coverage_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(step_coverage_test DISCOVERY_TIMEOUT 60)

add_executable(mcap_file_test mcap_file_test.cpp)
target_link_libraries(mcap_file_test PRIVATE herding_mcap GTest::gtest_main herding_warnings)
set_target_properties(mcap_file_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(mcap_file_test DISCOVERY_TIMEOUT 60)

foreach(case record_export independent_reader scene play_rerecord stalled_recorder kill9 bad_input live_tools)
  add_test(NAME logger_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/logger_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(logger_${case} PROPERTIES TIMEOUT 180 LABELS dds)
endforeach()
set_tests_properties(logger_stalled_recorder PROPERTIES TIMEOUT 300)  # three runs, one stopped 7 s

foreach(case agent_loss detection rejoin world_loss wait_for_world shutdown launch_agent_loss launch_respawn)
  add_test(NAME fault_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(fault_${case} PROPERTIES TIMEOUT 180 LABELS dds)
endforeach()
# The same faults with best-effort per-step readers (herd_launch's default).
foreach(case agent_loss rejoin world_loss)
  add_test(NAME fault_${case}_best_effort
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} best-effort)
  set_tests_properties(fault_${case}_best_effort PROPERTIES TIMEOUT 180 LABELS dds)
endforeach()

# A standby world taking the run over (kill -9 of the primary at three points, SIGSTOP, a recording).
foreach(case kill_early kill_approach kill_after_ts sigstop record)
  add_test(NAME standby_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/standby_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(standby_${case} PROPERTIES TIMEOUT 180 LABELS dds)
endforeach()

# Hosts in network namespaces (root; exit 77 means skipped where namespaces cannot be made).
foreach(case multicast discovery_server loss10 loss30 standby_partition standby_kill)
  add_test(NAME netns_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(netns_${case} PROPERTIES TIMEOUT 420 LABELS dds SKIP_RETURN_CODE 77)
endforeach()

# DDS Security (each case makes its own keystore; wire needs root for tcpdump and a namespace).
foreach(case secured_run intruder wrong_identity wire bad_files hidden_roles keystore list_counts)
  add_test(NAME security_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(security_${case} PROPERTIES TIMEOUT 300 LABELS dds SKIP_RETURN_CODE 77)
endforeach()

# Fast DDS 2.9.0-2.9.1: the SecurityManager race fix is in every executable that makes a secured
# participant (agents/CMakeLists.txt), and the library calls it.
get_target_property(herding_race_fix_type herding_fastdds_race_fix TYPE)
if(herding_race_fix_type STREQUAL "OBJECT_LIBRARY")
  add_test(NAME security_race_fix
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/race_fix_test.sh $<TARGET_FILE:herd_world> $<TARGET_FILE:herd_attacker>
            $<TARGET_FILE:herd_defender> $<TARGET_FILE:herd_logger> $<TARGET_FILE:bench_dds> $<TARGET_FILE:intruder>)
  set_tests_properties(security_race_fix PROPERTIES TIMEOUT 60 LABELS dds)
endif()

# herd_logger serve: a Foxglove client, slow and vanished clients, bad client messages, the page in
# headless Chromium, a secured run watched live (domains 200-204, ports 18765-18769).
foreach(case foxglove_client slow_clients max_rate malformed browser secured)
  add_test(NAME serve_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/serve_test.sh ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(serve_${case} PROPERTIES TIMEOUT 300 LABELS dds)
endforeach()
set_tests_properties(serve_secured PROPERTIES TIMEOUT 400)  # a whole 150 s run at 175-230 steps/s

# Multi-process DDS cases run one at a time: on two cores a neighbouring run's six processes would
# decide their deadlines (detection, rejoin, shutdown, wall-clock rate) and starve recorders.
get_property(herding_all_tests DIRECTORY PROPERTY TESTS)
foreach(t ${herding_all_tests})
  get_test_property(${t} LABELS labels)
  if(labels STREQUAL "dds")
    set_tests_properties(${t} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()
