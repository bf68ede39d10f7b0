find_package(Threads REQUIRED)

add_executable(herd_sim herd_sim_main.cpp)
target_link_libraries(herd_sim PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(herd_field herd_field_main.cpp)
target_link_libraries(herd_field PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(bench_core bench_core_main.cpp)
target_link_libraries(bench_core PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(herd_metrics herd_metrics_main.cpp)
target_link_libraries(herd_metrics PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(bench_dds bench_dds_main.cpp)
target_link_libraries(bench_dds PRIVATE herding_nodes herding_fastdds_race_fix CLI11::CLI11 herding_warnings)

# herd_logger: its parts in tools/logger/ (pure: mcap, scene, export, foxglove; DDS: wire, recording).
add_subdirectory(logger)

add_executable(make_scale_scenario make_scale_scenario_main.cpp)
target_link_libraries(make_scale_scenario PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(herd_batch herd_batch_main.cpp)
target_link_libraries(herd_batch PRIVATE herding_core CLI11::CLI11 Threads::Threads herding_warnings)
