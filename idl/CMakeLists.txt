# herding_idl: the wire types, generated from herding.idl by Debian's fastddsgen at build time into
# the build folder (never committed).
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(HERDING_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(HERDING_IDL_SOURCES
  ${HERDING_IDL_OUT}/herding.cxx
  ${HERDING_IDL_OUT}/herding.h
  ${HERDING_IDL_OUT}/herdingPubSubTypes.cxx
  ${HERDING_IDL_OUT}/herdingPubSubTypes.h)
add_custom_command(
  OUTPUT ${HERDING_IDL_SOURCES}
  # fastddsgen needs its -d folder to exist.
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HERDING_IDL_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${HERDING_IDL_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/herding.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/herding.idl
  COMMENT "fastddsgen herding.idl"
  VERBATIM)
add_library(herding_idl STATIC ${HERDING_IDL_SOURCES})
# Generated code: no project warnings on it.
target_include_directories(herding_idl SYSTEM PUBLIC ${HERDING_IDL_OUT})
target_compile_features(herding_idl PUBLIC cxx_std_17)
target_link_libraries(herding_idl PUBLIC fastrtps fastcdr)
set_target_properties(herding_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
