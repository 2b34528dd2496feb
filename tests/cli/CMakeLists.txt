# End-to-end tests of the isoray command line: exit codes, messages and
find_package(nlohmann_json 3 REQUIRED)
# output files, run against the built binary.
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE isoray::engine isoray_test_support
  GTest::gtest_main isoray_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE ISORAY_CLI="$<TARGET_FILE:isoray>")
add_dependencies(cli_test isoray)
isoray_discover_tests(cli_test unit)

# `isoray mesh --max-memory` (streamed meshing) against the same binary.
add_executable(stream_cli_test stream_cli_test.cpp)
target_link_libraries(stream_cli_test PRIVATE isoray::engine isoray_test_support
  isoray_test_main isoray_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(stream_cli_test PRIVATE ISORAY_CLI="$<TARGET_FILE:isoray>")
add_dependencies(stream_cli_test isoray)
isoray_discover_tests(stream_cli_test unit)

# The 4 GiB volume meshed within 1 GiB (slow: writes and reads the volume).
if(ISORAY_BUILD_SLOW_TESTS)
  add_executable(stream_cli_slow_test stream_cli_slow_test.cpp)
  target_link_libraries(stream_cli_slow_test PRIVATE isoray::engine isoray_test_support
    isoray_test_main isoray_warnings nlohmann_json::nlohmann_json)
  target_compile_definitions(stream_cli_slow_test PRIVATE ISORAY_CLI="$<TARGET_FILE:isoray>")
  add_dependencies(stream_cli_slow_test isoray)
  isoray_discover_tests(stream_cli_slow_test slow)
endif()
