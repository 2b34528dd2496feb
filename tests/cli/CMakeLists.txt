# End-to-end tests of the isoray command line: exit codes, messages and
# output files, run against the built binary.
find_package(nlohmann_json 3 REQUIRED)

function(isoray_add_cli_test name label)
  if(label STREQUAL "slow" AND NOT ISORAY_BUILD_SLOW_TESTS)
    return()
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE isoray::engine isoray_test_support
    isoray_test_main isoray_warnings nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE ISORAY_CLI="$<TARGET_FILE:isoray>")
  add_dependencies(${name} isoray)
  isoray_discover_tests(${name} ${label})
endfunction()

isoray_add_cli_test(cli_test unit)
# `isoray mesh --max-memory` (streamed meshing); the slow one meshes a 4 GiB
# volume within 1 GiB.
isoray_add_cli_test(stream_cli_test unit)
isoray_add_cli_test(stream_cli_slow_test slow)
