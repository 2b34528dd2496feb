find_package(benchmark REQUIRED)
add_executable(isoray_bench
  bench_main.cpp
  marching_cubes_bench.cpp
  classify_cell_bench.cpp
  octree_build_bench.cpp
  extract_compare_bench.cpp
  adaptive_bench.cpp
  region_bench.cpp
  simplify_bench.cpp
  min_feature_bench.cpp
)
target_link_libraries(isoray_bench PRIVATE isoray::engine benchmark::benchmark
  isoray_warnings)
target_compile_definitions(isoray_bench PRIVATE
  ISORAY_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  ISORAY_REPO_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_subdirectory(peers)

# A generated volume as a raw file (scripts/mpi-report.sh); not run by CI.
add_executable(isoray_write_volume write_volume.cpp)
target_link_libraries(isoray_write_volume PRIVATE isoray::engine isoray_warnings)

# Streamed meshing's heap and time (bench/stream_bench.cpp): its own binary,
# as it counts every allocation.
add_executable(isoray_stream_bench stream_bench.cpp)
target_link_libraries(isoray_stream_bench PRIVATE isoray::engine benchmark::benchmark
  isoray_warnings)

# Diagnostic: where the dual mesh's self-intersections come from (see the
# file's comment); not run by CI.
add_executable(isoray_census_self_intersections census_self_intersections.cpp)
target_link_libraries(isoray_census_self_intersections PRIVATE isoray::engine
  CGAL::CGAL isoray_warnings)

# Diagnostic: where the embedded mesh's thin triangles come from and how
# many no cone apex could avoid (see the file's comment); not run by CI.
add_executable(isoray_census_thin_triangles census_thin_triangles.cpp)
target_link_libraries(isoray_census_thin_triangles PRIVATE isoray::engine
  isoray_warnings)

# Refactoring guard: a hash per mesh over every extract option (see the
# file's comment; scripts/mesh-hashes.sh); not run by CI.
add_executable(isoray_mesh_hashes mesh_hashes.cpp)
target_link_libraries(isoray_mesh_hashes PRIVATE isoray::engine isoray_warnings)
target_compile_definitions(isoray_mesh_hashes PRIVATE
  ISORAY_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

# The terrain example's costs (bench/terrain_bench.cpp), when it is built.
if(TARGET isoray_terrain)
  add_executable(isoray_terrain_bench terrain_bench.cpp)
  target_link_libraries(isoray_terrain_bench PRIVATE isoray_terrain benchmark::benchmark
    isoray_warnings)
  target_compile_definitions(isoray_terrain_bench PRIVATE
    TERRAIN_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()

# The sculpt example's costs (bench/sculpt_bench.cpp), when it is built.
if(TARGET isoray_sculpt)
  add_executable(isoray_sculpt_bench sculpt_bench.cpp)
  target_link_libraries(isoray_sculpt_bench PRIVATE isoray_sculpt benchmark::benchmark
    isoray_warnings)
endif()
