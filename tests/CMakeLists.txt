find_package(GTest REQUIRED)
include(GoogleTest)

# GoogleTest's main, run in an arena of ISORAY_TEST_THREADS threads when set
# (support/test_main.cpp).
add_library(isoray_test_main STATIC support/test_main.cpp)
target_link_libraries(isoray_test_main PUBLIC GTest::gtest
  PRIVATE isoray::octree isoray_warnings)

# One executable per test source, named after it; `LABEL` is unit or slow.
function(isoray_add_test source label)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE isoray::engine isoray_test_support
    isoray_test_main isoray_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label}
    DISCOVERY_TIMEOUT 60)
endfunction()

add_library(isoray_test_support INTERFACE)
target_include_directories(isoray_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(isoray_test_support INTERFACE
  ISORAY_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  ISORAY_REPO_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

isoray_add_test(octree/morton_test.cpp unit)
isoray_add_test(octree/parallel_test.cpp unit)
# octree tests link isoray::octree only: octree/ must build and pass
# without the engine (dependency direction engine → octree).
function(isoray_add_octree_test source label)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE isoray::octree isoray_test_support
    isoray_test_main isoray_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label}
    DISCOVERY_TIMEOUT 60)
endfunction()
isoray_add_octree_test(octree/cell_key_test.cpp unit)
isoray_add_octree_test(octree/octree_test.cpp unit)
isoray_add_octree_test(octree/subdivide_test.cpp unit)
isoray_add_octree_test(octree/dual_traversal_test.cpp unit)
isoray_add_octree_test(octree/neighbours_test.cpp unit)
isoray_add_octree_test(octree/coarsen_test.cpp unit)
isoray_add_octree_test(octree/validate_test.cpp unit)
isoray_add_test(engine/volume_test.cpp unit)
isoray_add_test(engine/generate_volume_test.cpp unit)
isoray_add_test(engine/read_volume_test.cpp unit)
isoray_add_test(engine/write_mesh_test.cpp unit)
isoray_add_test(engine/split_quads_test.cpp unit)
isoray_add_test(engine/huge_pages_test.cpp unit)
isoray_add_test(engine/deferred_test.cpp unit)
isoray_add_test(engine/sample_sign_test.cpp unit)
isoray_add_test(engine/marching_cubes_table_test.cpp unit)
isoray_add_test(engine/marching_cubes_test.cpp unit)
isoray_add_test(support/mesh_checks_test.cpp unit)
isoray_add_test(engine/trilinear_topology_test.cpp unit)
isoray_add_test(engine/dual_contour_test.cpp unit)
isoray_add_test(engine/dual_contour_workspace_test.cpp unit)
isoray_add_test(engine/embedded_mesh_test.cpp unit)
isoray_add_test(engine/tie_topology_test.cpp unit)
isoray_add_test(engine/tie_real_volumes_slow_test.cpp slow)
isoray_add_test(engine/dual_contour_lattice_test.cpp slow)
isoray_add_test(engine/adaptive_contour_test.cpp unit)
isoray_add_test(engine/adaptive_embedded_test.cpp unit)
isoray_add_test(engine/fit_leaf_cone_test.cpp unit)
isoray_add_test(engine/extract_test.cpp unit)
isoray_add_test(engine/adaptive_embedded_slow_test.cpp slow)
isoray_add_test(engine/build_octree_test.cpp unit)
isoray_add_test(engine/adaptive_contour_slow_test.cpp slow)
isoray_add_test(engine/score_quality_test.cpp unit)
isoray_add_test(engine/compare_methods_test.cpp unit)
isoray_add_test(engine/read_polygon_soup_test.cpp unit)
# cell topology (issue 3)
isoray_add_test(engine/solve_cubic_test.cpp unit)
isoray_add_test(engine/classify_cell_test.cpp unit)
isoray_add_test(engine/classify_cell_slow_test.cpp slow)
isoray_add_test(engine/place_points_test.cpp unit)
isoray_add_test(engine/cell_census_test.cpp unit)

if(ISORAY_BUILD_EXAMPLES)
  add_subdirectory(cli)
endif()

# The reader test writes NRRD files through Teem directly.
target_link_libraries(read_volume_test PRIVATE isoray_teem)
target_link_libraries(compare_methods_test PRIVATE nlohmann_json::nlohmann_json)

# Another CMake project can find_package(isoray) and link isoray::engine.
add_test(NAME InstallConsumer.FindPackageAndLink
  COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install-check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(InstallConsumer.FindPackageAndLink PROPERTIES
  LABELS slow TIMEOUT 600)
