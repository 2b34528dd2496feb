# isoray::engine — volumes, extraction stages, meshes, I/O.
add_library(isoray_engine
  volume.cpp
  read_volume.cpp
  generate_volume.cpp
  to_openmesh.cpp
  write_mesh.cpp
  atomic_file.cpp
  baselines/marching_cubes_table.cpp
  baselines/marching_cubes.cpp
  plan_cell_vertices.cpp
  dual_contour.cpp
  triangulate_cells.cpp
  triangles_intersect.cpp
  split_quads.cpp
  build_octree.cpp
  adaptive_contour.cpp
  collapse_embedded.cpp
  fit_leaf_cone.cpp
  extract.cpp
  # mesh quality scoring and method comparison (issue: scoring)
  score_quality.cpp
  read_polygon_soup.cpp
  compare_methods.cpp
  plot_report.cpp
  # cell topology (issue 3)
  solve_cubic.cpp
  configuration_table.cpp
  classify_cell.cpp
  place_points.cpp
  cell_census.cpp
)
add_library(isoray::engine ALIAS isoray_engine)
set_target_properties(isoray_engine PROPERTIES EXPORT_NAME engine
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(isoray_engine PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/isoray>)
target_compile_features(isoray_engine PUBLIC cxx_std_20)
target_link_libraries(isoray_engine
  PUBLIC isoray::octree Eigen3::Eigen OpenMesh::Core
  PRIVATE isoray_teem CGAL::CGAL PkgConfig::ISORAY_PLPLOT
    nlohmann_json::nlohmann_json $<BUILD_INTERFACE:isoray_warnings>
    $<BUILD_INTERFACE:isoray_codegen>)
# OpenMesh's headers need _USE_MATH_DEFINES on some platforms only; its
# config adds nothing else we need.

install(TARGETS isoray_engine EXPORT isorayTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isoray/engine
  FILES_MATCHING PATTERN "*.h")
