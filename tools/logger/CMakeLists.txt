# herd_logger and its parts. Pure, unit-tested without a middleware: mcap/ (the file format),
# scene/ (foxglove.SceneUpdate), recording/run_export (a recording back into a run folder),
# foxglove/ (the WebSocket protocol, HTTP and the viewer page). Over DDS: wire/ (raw samples and
# the readers), recording/recorder; serve and the main wire them together.

add_library(herding_mcap STATIC mcap/mcap_file.cpp)
target_include_directories(herding_mcap PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(herding_mcap PUBLIC cxx_std_17)
target_link_libraries(herding_mcap PRIVATE herding_warnings)

# The live and recorded scene (foxglove.SceneUpdate JSON), over the core. Foxglove's JSON schema
# is compiled in from scene/foxglove_scene_update.schema.json.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/scene/foxglove_scene_update.schema.json HERDING_SCENE_SCHEMA)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene/foxglove_scene_update.schema.json)
configure_file(scene/scene_schema.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp @ONLY)
add_library(herding_scene STATIC scene/scene.cpp ${CMAKE_CURRENT_BINARY_DIR}/scene_schema.cpp)
target_include_directories(herding_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_scene PUBLIC herding_core PRIVATE nlohmann_json::nlohmann_json herding_warnings)

# herd_logger export: a recorded run back into herd_sim's run folder, over the core; and which
# steps a recording holds (the recorder's check too).
add_library(herding_run_export STATIC recording/run_export.cpp recording/step_coverage.cpp)
target_include_directories(herding_run_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_run_export PUBLIC herding_core PRIVATE herding_warnings)

# herd_logger serve's protocols: Foxglove WebSocket and HTTP (Boost.Beast, header-only) and the
# viewer page, embedded from its HTML file.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/viewer_page.html HERDING_VIEWER_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/viewer_page.html)
configure_file(foxglove/viewer_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp @ONLY)
add_library(herding_foxglove STATIC foxglove/foxglove_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
target_include_directories(herding_foxglove PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(herding_foxglove PUBLIC cxx_std_17)
target_link_libraries(herding_foxglove PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads herding_warnings)
target_compile_definitions(herding_foxglove PRIVATE BOOST_ASIO_NO_DEPRECATED)

# The project's topics as raw CDR samples (MCAP's payloads) and the readers that take them.
file(READ ${PROJECT_SOURCE_DIR}/idl/herding.idl HERDING_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/herding.idl)
configure_file(wire/idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp @ONLY)
add_library(herding_logger_wire STATIC wire/wire_samples.cpp wire/taps.cpp ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp)
target_include_directories(herding_logger_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(herding_logger_wire PUBLIC herding_dds PRIVATE nlohmann_json::nlohmann_json herding_warnings)

add_library(herding_recording STATIC recording/recorder.cpp)
target_link_libraries(herding_recording PUBLIC herding_logger_wire herding_mcap PRIVATE herding_scene herding_run_export
                      herding_warnings)

add_executable(herd_logger herd_logger_main.cpp serve.cpp)
target_link_libraries(herd_logger PRIVATE herding_nodes herding_fastdds_race_fix herding_recording herding_run_export
                      herding_scene herding_foxglove CLI11::CLI11 nlohmann_json::nlohmann_json herding_warnings)
