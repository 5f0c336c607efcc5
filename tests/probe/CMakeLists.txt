# lunar-dds-probe: a passive participant that prints what DDS discovery announces (JSON lines), and
# the integration test that uses it to prove guidance reads no truth.
add_executable(lunar-dds-probe dds_discovery_probe.cpp)
target_link_libraries(lunar-dds-probe PRIVATE lunar::dds fastrtps fastcdr CLI11::CLI11 nlohmann_json::nlohmann_json
                      lunar_warnings)
set_target_properties(lunar-dds-probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_test(NAME integration.truth_isolation
  COMMAND ${CMAKE_SOURCE_DIR}/tests/integration/truth_isolation_test.sh $<TARGET_FILE_DIR:lunar-bench>
          $<TARGET_FILE_DIR:lunar-dds-probe> ${CMAKE_CURRENT_BINARY_DIR}/integration-truth-isolation)
# (COST: a test of the DDS lock, ordered as those of tests/CMakeLists.txt, lunar_order_tests.)
set_tests_properties(integration.truth_isolation PROPERTIES LABELS integration RESOURCE_LOCK dds_shm COST 2000 TIMEOUT 300
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
