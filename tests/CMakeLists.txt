find_package(GTest REQUIRED)
include(GoogleTest)

# GoogleTest's main, run in an arena of ISORAY_TEST_THREADS threads when set
# (support/test_main.cpp).
add_library(isoray_test_main STATIC support/test_main.cpp)
target_link_libraries(isoray_test_main PUBLIC GTest::gtest
  PRIVATE isoray::octree isoray_warnings)

# One executable per test source, named after it; `LABEL` is unit or slow.
function(isoray_add_test source label)
  if(label STREQUAL "slow" AND NOT ISORAY_BUILD_SLOW_TESTS)
    return()
  endif()
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE isoray::engine isoray_test_support
    isoray_test_main isoray_warnings)
  isoray_discover_tests(${name} ${label})
endfunction()

# Each TEST of a program as a ctest test. Slow-labelled ones carry a higher
# COST so that `ctest -j` starts them first: on a clean build dir (CI) ctest
# has no timings yet and would otherwise start them in declaration order,
# leaving a long test to run alone at the end.
function(isoray_discover_tests name label)
  set(cost 1)
  if(label STREQUAL "slow")
    set(cost 100)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} COST ${cost}
    DISCOVERY_TIMEOUT 60)
endfunction()

add_library(isoray_test_support INTERFACE)
target_include_directories(isoray_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(isoray_test_support INTERFACE
  ISORAY_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  ISORAY_REPO_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# Some checks use CGAL directly: with the engine's configuration
# (CGAL_DISABLE_GMP, cmake/Dependencies.cmake), one per program.
target_link_libraries(isoray_test_support INTERFACE CGAL::CGAL)

isoray_add_test(octree/morton_test.cpp unit)
isoray_add_test(octree/parallel_test.cpp unit)
# octree tests link isoray::octree only: octree/ must build and pass
# without the engine (dependency direction engine → octree).
function(isoray_add_octree_test source label)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE isoray::octree isoray_test_support
    isoray_test_main isoray_warnings)
  isoray_discover_tests(${name} ${label})
endfunction()
isoray_add_octree_test(octree/cell_key_test.cpp unit)
isoray_add_octree_test(octree/octree_test.cpp unit)
isoray_add_octree_test(octree/subdivide_test.cpp unit)
isoray_add_octree_test(octree/dual_traversal_test.cpp unit)
isoray_add_octree_test(octree/neighbours_test.cpp unit)
isoray_add_octree_test(octree/coarsen_test.cpp unit)
isoray_add_octree_test(octree/validate_test.cpp unit)
isoray_add_test(engine/volume/volume_test.cpp unit)
isoray_add_test(engine/volume/generate_volume_test.cpp unit)
isoray_add_test(engine/volume/cached_source_test.cpp unit)
isoray_add_test(engine/io/read_volume_test.cpp unit)
isoray_add_test(engine/io/file_source_test.cpp unit)
target_link_libraries(file_source_test PRIVATE isoray_teem)
isoray_add_test(engine/io/write_mesh_test.cpp unit)
isoray_add_test(engine/io/write_gltf_test.cpp unit)
isoray_add_test(engine/io/write_streamed_mesh_test.cpp unit)
target_link_libraries(write_gltf_test PRIVATE TinyGLTF::TinyGLTF)
isoray_add_test(engine/mesh/split_quads_test.cpp unit)
isoray_add_test(engine/mesh/simplify_mesh_test.cpp unit)
isoray_add_test(engine/mesh/simplify_mesh_slow_test.cpp slow)
isoray_add_test(engine/mesh/remove_small_components_test.cpp unit)
isoray_add_test(engine/mesh/remove_small_handles_test.cpp unit)
isoray_add_test(engine/detail/huge_pages_test.cpp unit)
isoray_add_test(engine/detail/deferred_test.cpp unit)
isoray_add_test(engine/detail/sample_sign_test.cpp unit)
isoray_add_test(engine/baselines/marching_cubes_table_test.cpp unit)
isoray_add_test(engine/baselines/marching_cubes_test.cpp unit)
isoray_add_test(support/mesh_checks_test.cpp unit)
isoray_add_test(engine/cell/trilinear_topology_test.cpp unit)
isoray_add_test(engine/uniform/place_cell_vertices_test.cpp unit)
isoray_add_test(engine/uniform/dual_contour_test.cpp unit)
isoray_add_test(engine/uniform/dual_contour_slow_test.cpp slow)
isoray_add_test(engine/uniform/dual_contour_workspace_test.cpp unit)
isoray_add_test(engine/uniform/embedded_mesh_test.cpp unit)
isoray_add_test(engine/uniform/tie_topology_test.cpp unit)
isoray_add_test(engine/uniform/tie_topology_slow_test.cpp slow)
isoray_add_test(engine/uniform/tie_real_volumes_slow_test.cpp slow)
isoray_add_test(engine/uniform/dual_contour_lattice_test.cpp slow)
isoray_add_test(engine/adaptive/adaptive_contour_test.cpp unit)
isoray_add_test(engine/adaptive/adaptive_embedded_test.cpp unit)
isoray_add_test(engine/adaptive/fit_leaf_cone_test.cpp unit)
isoray_add_test(engine/adaptive/place_leaf_vertices_test.cpp unit)
isoray_add_test(engine/region/mesh_region_test.cpp unit)
isoray_add_test(engine/region/mesh_adaptive_region_test.cpp unit)
isoray_add_test(engine/region/mesh_adaptive_region_slow_test.cpp slow)
isoray_add_test(engine/region/chunked_mesher_test.cpp unit)
isoray_add_test(engine/region/chunked_mesher_slow_test.cpp slow)
isoray_add_test(engine/region/stream_mesh_test.cpp unit)
isoray_add_test(engine/extract_test.cpp unit)
isoray_add_test(engine/extract_slow_test.cpp slow)
isoray_add_test(engine/adaptive/adaptive_embedded_slow_test.cpp slow)
isoray_add_test(engine/adaptive/build_octree_test.cpp unit)
isoray_add_test(engine/adaptive/adaptive_contour_slow_test.cpp slow)
isoray_add_test(engine/quality/score_quality_test.cpp unit)
isoray_add_test(engine/quality/compare_methods_test.cpp unit)
isoray_add_test(engine/io/read_polygon_soup_test.cpp unit)
# cell topology (issue 3)
isoray_add_test(engine/cell/solve_cubic_test.cpp unit)
isoray_add_test(engine/cell/classify_cell_test.cpp unit)
isoray_add_test(engine/cell/classify_cell_slow_test.cpp slow)
isoray_add_test(engine/cell/place_points_test.cpp unit)
isoray_add_test(engine/cell/place_points_slow_test.cpp slow)
isoray_add_test(engine/cell/cell_census_test.cpp unit)

if(ISORAY_BUILD_EXAMPLES)
  add_subdirectory(cli)
endif()

# The reader test writes NRRD files through Teem directly.
target_link_libraries(read_volume_test PRIVATE isoray_teem)
target_link_libraries(compare_methods_test PRIVATE nlohmann_json::nlohmann_json)

# Other CMake projects find_package(isoray) and link isoray::core alone (with
# none of the other layers' dependencies found or linked) or isoray::engine.
if(ISORAY_BUILD_SLOW_TESTS)
add_test(NAME InstallConsumer.FindPackageAndLink
  COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install-check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(InstallConsumer.FindPackageAndLink PROPERTIES
  LABELS slow COST 100 TIMEOUT 600)
endif()
# The example apps' tests, when the examples are built.
if(TARGET isoray_terrain)
  add_subdirectory(examples)
endif()
# isoray-mpi's tests, when it is built.
if(TARGET isoray_mpi)
  add_subdirectory(mpi)
endif()
