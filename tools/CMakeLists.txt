add_executable(herd_sim herd_sim_main.cpp)
target_link_libraries(herd_sim PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(herd_field herd_field_main.cpp)
target_link_libraries(herd_field PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(bench_core bench_core_main.cpp)
target_link_libraries(bench_core PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(herd_metrics herd_metrics_main.cpp)
target_link_libraries(herd_metrics PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(bench_dds bench_dds_main.cpp)
target_link_libraries(bench_dds PRIVATE herding_dds CLI11::CLI11 herding_warnings)
