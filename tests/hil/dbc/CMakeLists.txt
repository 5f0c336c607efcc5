# The DBC against the codec, read by a third-party parser (see dbc_agreement_test.sh).
add_executable(can_dbc_tool can_dbc_tool.cpp)
target_link_libraries(can_dbc_tool PRIVATE lunar::can_codec nlohmann_json::nlohmann_json lunar_warnings)
add_test(NAME hil.dbc_agrees_with_codec
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dbc_agreement_test.sh ${CMAKE_CURRENT_SOURCE_DIR}
          ${LUNAR_SOURCE_DIR}/hil/dbc/lunar_hil.dbc ${LUNAR_SOURCE_DIR}/hil/dbc/lunar_hil_fd.dbc
          ${CMAKE_CURRENT_BINARY_DIR}/work $<TARGET_FILE:can_dbc_tool>)
set_tests_properties(hil.dbc_agrees_with_codec PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT "${LUNAR_TEST_ENV}")
