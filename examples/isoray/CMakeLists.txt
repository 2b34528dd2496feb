find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(isoray main.cpp score_commands.cpp stream_command.cpp)
target_link_libraries(isoray PRIVATE isoray::engine CLI11::CLI11
  nlohmann_json::nlohmann_json isoray_warnings)
# examples/common's header-only parts (progress, atomic text files); not its
# library, which links OSMesa.
target_include_directories(isoray PRIVATE ${PROJECT_SOURCE_DIR}/examples/common)
set_target_properties(isoray PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(isoray PRIVATE
  ISORAY_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  ISORAY_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/isoray")
install(TARGETS isoray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/data/nut.nhdr ${PROJECT_SOURCE_DIR}/data/nut.raw
  ${PROJECT_SOURCE_DIR}/data/README.md
  DESTINATION ${CMAKE_INSTALL_DATADIR}/isoray)
