# The sculpt example (docs/sculpt.md): a destructible voxel world on the
# engine's public API, CLI11 and nlohmann-json for its command line and
# report, the examples' common OSMesa renderer for its picture.
# `isoray_sculpt` is everything but main, for the tests and the benchmark.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(isoray_sculpt STATIC brush.cpp script.cpp sculpt_world.cpp render.cpp)
target_include_directories(isoray_sculpt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(isoray_sculpt PUBLIC isoray::engine isoray_examples_common
  PRIVATE isoray_warnings)

add_executable(sculpt main.cpp)
target_link_libraries(sculpt PRIVATE isoray_sculpt CLI11::CLI11
  nlohmann_json::nlohmann_json isoray_warnings)
set_target_properties(sculpt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(sculpt PRIVATE
  SCULPT_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  SCULPT_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/isoray")
install(TARGETS sculpt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/data/sculpt/demo.txt
  DESTINATION ${CMAKE_INSTALL_DATADIR}/isoray/sculpt)
