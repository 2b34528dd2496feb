# The engine in three layers, each a target whose dependencies only its
# users pull in (also through the installed package config, by component):
#
#   isoray::core     volume → mesh: volumes, generators, cell topology, the
#                    uniform, adaptive and Marching Cubes meshers, extract.
#                    Needs Eigen and oneTBB (through isoray::octree).
#   isoray::io       volume readers (raw, NRRD through Teem) and mesh
#                    writers (PLY/OBJ/OFF/STL through OpenMesh and CGAL's
#                    stream I/O), atomic files, mesh simplification
#                    (OpenMesh's decimater). Needs OpenMesh and Teem.
#   isoray::quality  mesh scoring, method comparison and report plots.
#                    Needs PLplot.
#   isoray::engine   all three.
#
# CGAL and nlohmann-json are header-only here: CGAL is built with
# CGAL_DISABLE_GMP (cmake/Dependencies.cmake), so its exact predicates fall
# back on its own header-only multiprecision types and nothing of CGAL, GMP
# or MPFR reaches a link line; both are BUILD_INTERFACE-only.

function(isoray_engine_layer target export_name)
  add_library(isoray::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name}
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/isoray>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:isoray_warnings>
    $<BUILD_INTERFACE:isoray_codegen>)
endfunction()

add_library(isoray_core
  extract.cpp
  volume/volume.cpp
  volume/generate_volume.cpp
  volume/sample_source.cpp
  volume/cached_source.cpp
  cell/solve_cubic.cpp
  cell/configuration_table.cpp
  cell/classify_cell.cpp
  cell/place_points.cpp
  cell/cell_census.cpp
  mesh/split_quads.cpp
  mesh/triangles_intersect.cpp
  mesh/remove_small_components.cpp
  mesh/remove_small_handles.cpp
  uniform/plan_cell_vertices.cpp
  uniform/dual_contour.cpp
  uniform/find_active_cells.cpp
  uniform/plan_cells.cpp
  uniform/count_faces.cpp
  uniform/place_cell_vertices.cpp
  uniform/untangle_pillows.cpp
  uniform/fill_mesh.cpp
  uniform/finish_mesh.cpp
  uniform/triangulate_cells.cpp
  adaptive/index_fine_surface.cpp
  adaptive/build_octree.cpp
  adaptive/collapse_embedded.cpp
  adaptive/place_leaf_vertices.cpp
  adaptive/collapse_fine_faces.cpp
  adaptive/fit_leaf_cone.cpp
  adaptive/find_leaves_to_split.cpp
  adaptive/adaptive_contour.cpp
  region/detail/region_copy.cpp
  region/decide_brick_leaves.cpp
  region/mesh_adaptive_region.cpp
  region/mesh_region.cpp
  region/chunked_mesher.cpp
  region/stream_mesh.cpp
  baselines/marching_cubes_table.cpp
  baselines/marching_cubes.cpp
)
isoray_engine_layer(isoray_core core)
target_link_libraries(isoray_core
  PUBLIC isoray::octree Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:CGAL::CGAL>)

add_library(isoray_io
  io/atomic_file.cpp
  io/read_volume.cpp
  io/file_source.cpp
  io/to_openmesh.cpp
  io/write_mesh.cpp
  io/write_gltf.cpp
  io/write_streamed_mesh.cpp
  io/read_polygon_soup.cpp
  mesh/simplify_mesh.cpp
)
isoray_engine_layer(isoray_io io)
target_link_libraries(isoray_io
  PUBLIC isoray::core OpenMesh::Core
  PRIVATE isoray_teem TinyGLTF::TinyGLTF $<BUILD_INTERFACE:CGAL::CGAL>)

add_library(isoray_quality
  quality/score_quality.cpp
  quality/score_topology.cpp
  quality/score_shape.cpp
  quality/score_accuracy.cpp
  quality/score_self_intersections.cpp
  quality/compare_methods.cpp
  quality/plot_report.cpp
)
isoray_engine_layer(isoray_quality quality)
target_link_libraries(isoray_quality
  PUBLIC isoray::core isoray::io
  PRIVATE PkgConfig::ISORAY_PLPLOT $<BUILD_INTERFACE:CGAL::CGAL>
    $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

add_library(isoray_engine INTERFACE)
add_library(isoray::engine ALIAS isoray_engine)
set_target_properties(isoray_engine PROPERTIES EXPORT_NAME engine)
target_link_libraries(isoray_engine INTERFACE isoray::core isoray::io
  isoray::quality)

install(TARGETS isoray_core EXPORT isorayCoreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS isoray_io EXPORT isorayIoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS isoray_quality isoray_engine EXPORT isorayQualityTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isoray/engine
  FILES_MATCHING PATTERN "*.h")
