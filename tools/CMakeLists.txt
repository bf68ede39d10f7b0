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

# herd_logger: MCAP files (pure, unit-tested) and the DDS side.
add_library(herding_mcap STATIC logger/mcap_file.cpp)
target_include_directories(herding_mcap PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(herding_mcap PUBLIC cxx_std_17)
target_link_libraries(herding_mcap PRIVATE herding_warnings)

file(READ ${PROJECT_SOURCE_DIR}/idl/herding.idl HERDING_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/herding.idl)
configure_file(logger/idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp @ONLY)

# The live and recorded scene (foxglove.SceneUpdate JSON): pure, over the core. Foxglove's JSON
# schema is compiled in from tools/logger/foxglove_scene_update.schema.json.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/logger/foxglove_scene_update.schema.json HERDING_SCENE_SCHEMA)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/logger/foxglove_scene_update.schema.json)
configure_file(logger/scene_schema.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp @ONLY)
add_library(herding_scene STATIC logger/scene.cpp ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp)
target_include_directories(herding_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_scene PUBLIC herding_core PRIVATE nlohmann_json::nlohmann_json herding_warnings)

# herd_logger export: a recorded run back into herd_sim's run folder; pure, over the core.
add_library(herding_run_export STATIC logger/run_export.cpp)
target_include_directories(herding_run_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_run_export PUBLIC herding_core PRIVATE herding_warnings)

# herd_logger serve: the Foxglove WebSocket protocol and HTTP (Boost.Beast, header-only) and the
# viewer page, embedded from its HTML file.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_library(herding_foxglove STATIC logger/foxglove_server.cpp)
target_include_directories(herding_foxglove PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(herding_foxglove PUBLIC cxx_std_17)
target_link_libraries(herding_foxglove PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads herding_warnings)
target_compile_definitions(herding_foxglove PRIVATE BOOST_ASIO_NO_DEPRECATED)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/logger/viewer_page.html HERDING_VIEWER_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/logger/viewer_page.html)
configure_file(logger/viewer_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp @ONLY)

add_executable(herd_logger logger/herd_logger_main.cpp logger/wire_samples.cpp logger/taps.cpp logger/recorder.cpp ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp
               logger/serve.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
target_link_libraries(herd_logger PRIVATE herding_nodes herding_fastdds_race_fix herding_mcap herding_scene herding_run_export herding_foxglove CLI11::CLI11 nlohmann_json::nlohmann_json herding_warnings)

add_executable(make_scale_scenario make_scale_scenario_main.cpp)
target_link_libraries(make_scale_scenario PRIVATE herding_core CLI11::CLI11 herding_warnings)

add_executable(herd_batch herd_batch_main.cpp)
target_link_libraries(herd_batch PRIVATE herding_core CLI11::CLI11 Threads::Threads herding_warnings)
