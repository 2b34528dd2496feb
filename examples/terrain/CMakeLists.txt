# The terrain example (docs/terrain.md): the engine's public API, GDAL for
# the DEM, libnoise for the caves, tinygltf through the engine's .glb
# writer, the examples' common OSMesa renderer for the pictures. `isoray_terrain` is everything but main, for the tests.
find_package(GDAL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# libnoise (Debian libnoise-dev) ships neither a CMake config nor a
# pkg-config file.
find_library(TERRAIN_NOISE_LIBRARY NAMES noise REQUIRED)
find_path(TERRAIN_NOISE_INCLUDE_DIR NAMES libnoise/noise.h REQUIRED)

add_library(isoray_terrain STATIC read_dem.cpp synthetic_dem.cpp terrain_field.cpp
  terrain_world.cpp fly_through.cpp render.cpp)
target_include_directories(isoray_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${TERRAIN_NOISE_INCLUDE_DIR})
target_link_libraries(isoray_terrain PUBLIC isoray::engine isoray_examples_common
  ${TERRAIN_NOISE_LIBRARY} PRIVATE GDAL::GDAL isoray_warnings)

add_executable(terrain main.cpp)
target_link_libraries(terrain PRIVATE isoray_terrain CLI11::CLI11
  nlohmann_json::nlohmann_json isoray_warnings)
set_target_properties(terrain PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(terrain PRIVATE
  TERRAIN_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  TERRAIN_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/isoray")
install(TARGETS terrain RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/data/luxembourg-elev.tif
  DESTINATION ${CMAKE_INSTALL_DATADIR}/isoray)
