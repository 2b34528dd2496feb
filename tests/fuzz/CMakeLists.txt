# libFuzzer targets, one per reader (scripts/fuzz.sh runs every fuzz_*
# executable built here on a copy of corpus/<target>/). A new target needs
# only its fuzz_<what>.cpp listed here and a corpus/fuzz_<what>/ directory.
function(isoray_add_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  # isoray::engine: fuzz_mesh_tiny_volume's crossing check scores meshes
  # (the quality layer). CGAL::CGAL: fuzz_read_polygon_soup uses it with
  # the engine's settings.
  target_link_libraries(${name} PRIVATE isoray::engine CGAL::CGAL isoray_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

isoray_add_fuzz_target(fuzz_read_nrrd)
isoray_add_fuzz_target(fuzz_read_raw)
isoray_add_fuzz_target(fuzz_generator_spec)
isoray_add_fuzz_target(fuzz_read_polygon_soup)
isoray_add_fuzz_target(fuzz_mesh_tiny_volume)
