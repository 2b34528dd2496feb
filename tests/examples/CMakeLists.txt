# The terrain example: its seams, topology and files (the library parts,
# linked directly), and its command line run as a user would.
find_package(nlohmann_json 3 REQUIRED)
add_executable(terrain_test terrain_test.cpp)
target_link_libraries(terrain_test PRIVATE isoray_terrain isoray_test_support
  isoray_test_main isoray_warnings nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF
  PkgConfig::EXAMPLES_STB)
target_compile_definitions(terrain_test PRIVATE TERRAIN_CLI="$<TARGET_FILE:terrain>")
add_dependencies(terrain_test terrain)
isoray_discover_tests(terrain_test unit)

# The sculpt example: brushes, edits' invariants, the script and the command
# line; the shipped script run with no arguments is in the slow program.
add_executable(sculpt_test sculpt_test.cpp)
target_link_libraries(sculpt_test PRIVATE isoray_sculpt isoray_test_support
  isoray_test_main isoray_warnings nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF
  PkgConfig::EXAMPLES_STB)
target_compile_definitions(sculpt_test PRIVATE SCULPT_CLI="$<TARGET_FILE:sculpt>")
add_dependencies(sculpt_test sculpt)
isoray_discover_tests(sculpt_test unit)
if(ISORAY_BUILD_SLOW_TESTS)
  add_executable(sculpt_slow_test sculpt_slow_test.cpp)
  target_link_libraries(sculpt_slow_test PRIVATE isoray_test_support isoray_test_main
    isoray::engine isoray_warnings nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
  target_compile_definitions(sculpt_slow_test PRIVATE SCULPT_CLI="$<TARGET_FILE:sculpt>")
  add_dependencies(sculpt_slow_test sculpt)
  isoray_discover_tests(sculpt_slow_test slow)
endif()
